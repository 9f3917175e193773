/** Validation shared by the filters: params merged over frozen defaults, and JSON state read back. */
import { checkOption } from '../errors.js';

/**
 * `{ ...current, ...options }` after checking that `options` is an object whose keys all exist in
 * `current` with the same type (finite number or boolean); throws `IMU_ERR_BAD_OPTION` naming the key.
 */
export function mergeParams<T extends object>(current: Readonly<T>, options: unknown, filter: string): T {
  if (options === undefined) return { ...current };
  checkOption(typeof options === 'object' && options !== null && !Array.isArray(options), filter, 'params must be an object');
  const known = current as Record<string, unknown>;
  for (const [key, value] of Object.entries(options as Record<string, unknown>)) {
    // Own keys only: 'constructor' or 'toString' from a page is an unknown param, not Object.prototype's.
    checkOption(Object.hasOwn(known, key), key, `unknown param of filter '${filter}' (known: ${Object.keys(known).join(', ')})`);
    const want = typeof known[key];
    if (want === 'number') checkOption(typeof value === 'number' && Number.isFinite(value), key, 'must be a finite number');
    else checkOption(typeof value === want, key, `must be a ${want}`);
  }
  return { ...current, ...(options as Partial<T>) };
}

/** `state[key]` as a finite number array of `length`; throws `IMU_ERR_BAD_OPTION` naming `state.key`. */
export function stateArray(state: object, key: string, length: number): number[] {
  checkOption(typeof state === 'object' && state !== null, 'state', 'must be an object');
  const v = (state as Record<string, unknown>)[key];
  checkOption(
    Array.isArray(v) && v.length === length && v.every((x) => typeof x === 'number' && Number.isFinite(x)),
    `state.${key}`,
    `must be an array of ${length} finite numbers`,
  );
  return v as number[];
}

/** `state[key]` as a boolean; throws `IMU_ERR_BAD_OPTION` naming `state.key`. */
export function stateBoolean(state: object, key: string): boolean {
  checkOption(typeof state === 'object' && state !== null, 'state', 'must be an object');
  const v = (state as Record<string, unknown>)[key];
  checkOption(typeof v === 'boolean', `state.${key}`, 'must be a boolean');
  return v as boolean;
}

/** `state[key]` as a finite number; throws `IMU_ERR_BAD_OPTION` naming `state.key`. */
export function stateNumber(state: object, key: string): number {
  checkOption(typeof state === 'object' && state !== null, 'state', 'must be an object');
  const v = (state as Record<string, unknown>)[key];
  checkOption(typeof v === 'number' && Number.isFinite(v), `state.${key}`, 'must be a finite number');
  return v as number;
}
