/**
 * Plain number arrays whose elements are doubles from the start. V8 keeps an array literal of
 * integers such as [0, 0, 0] as small integers; the first fraction stored turns it into doubles,
 * a new map, which deoptimises the code that used it. In a filter that change can come late
 * (an offset first accepted after a minute), and the rarely called code it deoptimises then runs
 * unoptimised for thousands of samples, boxing every double it computes.
 */

/** A plain array of `values` with double elements. */
export function doubleArray<T extends number[]>(...values: T): T {
  const a = values.map(() => 0.5) as T;
  for (let i = 0; i < values.length; i++) a[i] = values[i];
  return a;
}

/**
 * A plain array of `n` zeros with double elements: per-sample state slots. Not a Float64Array: once
 * any ArrayBuffer in the process has been detached (tsx's loader does, as can a transferred
 * buffer), V8 checks every typed-array access for a detached buffer, a load and a branch each.
 */
export function doubleZeros(n: number): number[] {
  const a: number[] = [];
  for (let i = 0; i < n; i++) a.push(0.5);
  a.fill(0);
  return a;
}
