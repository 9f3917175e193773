/**
 * Keeps clipped readings from steering any orientation filter (the same rule for every filter,
 * through the `OrientationFilter` interface only). A sample with an accelerometer axis at full
 * scale measures no direction of gravity, and one with a gyro axis at full scale turned faster
 * than it says: for such a sample the filter gets, instead of the measured acceleration, the
 * gravity its own estimate predicts (`q* ⊗ (0, 0, g) ⊗ q`), which makes every tilt correction — and
 * every bias update driven by it — zero, and no magnetometer. The gyro reading, the only one there
 * is, is still integrated. Allocation-free.
 *
 * Measured (docs/architecture.md, "Clipping"): with the firmware's ±16 g no bundled trial clips; at
 * ±4 g a clipped reading is a bound nearer the truth than "gravity only", so averaging filters
 * (VQF's inertial low-pass) score better with policy `pass` on the two trials that clip. The
 * policy is therefore an option; `withhold` is the default because a clipped reading is no
 * measurement of the direction of gravity.
 */
import { quatRotateInverse, type Quat } from '../math/quat.js';
import type { Vec3 } from '../math/vec3.js';
import type { OrientationFilter } from '../fusion/orientation-filter.js';
import { STANDARD_GRAVITY } from '../protocol/unit-converter.js';

const UP_G: Readonly<Vec3> = Object.freeze([0, 0, STANDARD_GRAVITY]) as unknown as Vec3;

/** What a filter gets for a clipped sample: `withhold` its corrections, or `pass` the reading as it is. */
export type ClipPolicy = 'withhold' | 'pass';

/** The policies, for option checks. */
export const CLIP_POLICIES: readonly ClipPolicy[] = Object.freeze(['withhold', 'pass']);

/** Feeds filters, withholding the corrections of clipped samples; see the file header. */
export class ClipGuard {
  private readonly q: Quat = [1, 0, 0, 0];
  private readonly acc: Vec3 = [0, 0, 0];

  constructor(readonly policy: ClipPolicy = 'withhold') {}

  /** `f.update` for one sample whose `clip` bits (ImuSample.clip) are given. */
  update(f: OrientationFilter, gyr: Readonly<Vec3>, acc: Readonly<Vec3>, mag: Readonly<Vec3> | null, dt: number, clip: number): void {
    if (clip === 0 || this.policy === 'pass') {
      f.update(gyr, acc, mag, dt);
      return;
    }
    f.update(gyr, quatRotateInverse(f.getQuat(this.q), UP_G, this.acc), null, dt);
  }
}
