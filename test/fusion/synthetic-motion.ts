/** Synthetic closed-form motions and error measures for the filter tests. */
import { quatAngleBetween, quatFromAxisAngle, quatMultiply, quatRotateInverse, type Quat } from '../../server/src/math/quat.js';
import type { Vec3 } from '../../server/src/math/vec3.js';
import type { OrientationFilter } from '../../server/src/fusion/orientation-filter.js';

export const G = 9.81;
/** Earth field in ENU, µT: north and down (mid-latitude). */
export const FIELD_ENU: Vec3 = [0, 20, -40];

/** Sensor-frame acc (m/s²) and mag (µT) of a sensor at rest in orientation `q`. */
export function staticReadings(q: Quat): { acc: Vec3; mag: Vec3 } {
  return { acc: quatRotateInverse(q, [0, 0, G]), mag: quatRotateInverse(q, FIELD_ENU) };
}

/** Feeds `n` samples of a sensor at rest in `q`; `gyr` defaults to zero (a bias can be passed). */
export function runStatic(f: OrientationFilter, q: Quat, n: number, dt: number, opts: { mag?: boolean; gyr?: Vec3 } = {}): void {
  const { acc, mag } = staticReadings(q);
  const gyr = opts.gyr ?? [0, 0, 0];
  for (let i = 0; i < n; i++) f.update(gyr, acc, opts.mag === false ? null : mag, dt);
}

/**
 * Feeds a constant body rate `omega` (rad/s) from orientation `q0` for `n` steps of `dt`, with the
 * exact acc/mag of each pose; returns the closed-form final orientation q0 ⊗ exp(ω·n·dt) and the
 * largest error (rad) seen after the first step.
 */
export function runConstantRotation(
  f: OrientationFilter,
  q0: Quat,
  omega: Vec3,
  n: number,
  dt: number,
  opts: { mag?: boolean } = {},
): { truth: Quat; maxErr: number } {
  const w = Math.hypot(omega[0], omega[1], omega[2]);
  const axis: Vec3 = w > 0 ? [omega[0] / w, omega[1] / w, omega[2] / w] : [1, 0, 0];
  let truth: Quat = q0;
  let maxErr = 0;
  const est: Quat = [1, 0, 0, 0];
  // The first sample initialises the filters from the pose at t = 0.
  let r = staticReadings(q0);
  f.update(omega, r.acc, opts.mag === false ? null : r.mag, dt);
  for (let i = 1; i <= n; i++) {
    truth = quatMultiply(q0, quatFromAxisAngle(axis, w * i * dt));
    r = staticReadings(truth);
    f.update(omega, r.acc, opts.mag === false ? null : r.mag, dt);
    maxErr = Math.max(maxErr, quatAngleBetween(f.getQuat(est), truth));
  }
  return { truth, maxErr };
}

/** Inclination (tilt) error between two sensor-to-earth orientations, rad. */
export function inclinationError(est: Quat, truth: Quat): number {
  const a = quatRotateInverse(est, [0, 0, 1]);
  const b = quatRotateInverse(truth, [0, 0, 1]);
  const c = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  return Math.atan2(Math.hypot(c[0], c[1], c[2]), a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
}

/** Heading error (rotation about earth up) of `est` relative to `truth`, rad, in [0, π]. */
export function headingError(est: Quat, truth: Quat): number {
  const e = quatMultiply(est, [truth[0], -truth[1], -truth[2], -truth[3]]);
  return 2 * Math.atan(Math.abs(e[3] / e[0]));
}
