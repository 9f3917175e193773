/**
 * What the filters get for a sample with an axis at full scale (the same rule for every filter,
 * through the `OrientationFilter` interface only). Policy `pass` (the default) feeds the reading as
 * it is; `withhold` feeds, instead of the measured acceleration, the gravity the filter's own
 * estimate predicts (`q* ⊗ (0, 0, g) ⊗ q`: no tilt correction, no bias update from it) and no
 * magnetometer, and still integrates the gyro.
 *
 * Why `pass` (docs/fusion.md, "Clipped readings"): on a clipped accelerometer axis the true value
 * lies beyond full scale and gravity's share of it within ±1 g, so the reading lies between the
 * gravity-only value and the truth, on every clipped axis of every sample: passing it is always
 * the smaller error. The filters' tilt correction averages the specific force (VQF low-passes it
 * in the inertial frame for seconds), counting on the linear acceleration to average out; replacing
 * the peaks by gravity removes one side of it and tilts the estimate (BROAD trial 16 at ±4 g:
 * VQF 8.5° passed, 19.9° withheld). A clipped gyro axis under-reads the turn and nothing can
 * restore the missing rotation; withholding the accelerometer and magnetometer then removes the
 * only corrections left. Clipping is still marked per sample, counted and shown (`status.clip`).
 */
import { quatRotateInverse, type Quat } from '../math/quat.js';
import type { Vec3 } from '../math/vec3.js';
import type { OrientationFilter } from '../fusion/orientation-filter.js';
import { STANDARD_GRAVITY } from '../protocol/unit-converter.js';

const UP_G: Readonly<Vec3> = Object.freeze([0, 0, STANDARD_GRAVITY]) as unknown as Vec3;

/** What a filter gets for a clipped sample: `withhold` its corrections, or `pass` the reading as it is. */
export type ClipPolicy = 'withhold' | 'pass';

/** The policies, for option checks. */
export const CLIP_POLICIES: readonly ClipPolicy[] = Object.freeze(['pass', 'withhold']);

/** The policy the bridge and the CLI use unless told otherwise. */
export const DEFAULT_CLIP_POLICY: ClipPolicy = 'pass';

/** Feeds filters under a {@link ClipPolicy}; see the file header. */
export class ClipGuard {
  private readonly q: Quat = [1, 0, 0, 0];
  private readonly acc: Vec3 = [0, 0, 0];

  constructor(readonly policy: ClipPolicy = DEFAULT_CLIP_POLICY) {}

  /** `f.update` for one sample whose `clip` bits (ImuSample.clip) are given. */
  update(f: OrientationFilter, gyr: Readonly<Vec3>, acc: Readonly<Vec3>, mag: Readonly<Vec3> | null, dt: number, clip: number): void {
    if (clip === 0 || this.policy === 'pass') {
      f.update(gyr, acc, mag, dt);
      return;
    }
    f.update(gyr, quatRotateInverse(f.getQuat(this.q), UP_G, this.acc), null, dt);
  }
}
