/** Discrete gain of a first-order low-pass. */

/** Gain of a first-order step with time constant `tau` s at period `dt` s (tau ≤ 0: follow at once). */
export function gainFromTau(tau: number, dt: number): number {
  return tau > 0 ? 1 - Math.exp(-dt / tau) : 1;
}
