/**
 * Accelerometer tilt only (the course's `EA` output): the orientation whose up axis is the
 * measured specific force, heading fixed at yaw 0 (z-y'-x''). Wrong under linear acceleration
 * by design; the gyro only feeds `getRate` for prediction.
 */
import { quatCopy, quatFromAccMag, quatIdentity, type Quat } from '../math/quat.js';
import { vec3Copy, vec3IsFinite, vec3Norm, vec3Set, type Vec3 } from '../math/vec3.js';
import { checkOption } from '../errors.js';
import type { FilterFlags, OrientationFilter } from './orientation-filter.js';
import { mergeParams, stateArray, stateBoolean } from './filter-validation.js';

/** Params of {@link AccelTilt}. */
export interface AccelTiltParams {
  /** Time constant of a first-order low-pass on the accelerometer before the tilt, s, ≥ 0; default 0 (raw). */
  tau: number;
}

export const DEFAULT_ACCEL_TILT_PARAMS: Readonly<AccelTiltParams> = Object.freeze({ tau: 0 });

/** Accelerometer-only tilt (registry name `'accel-tilt'`). */
export class AccelTilt implements OrientationFilter {
  readonly name = 'accel-tilt';
  readonly usesMag = false;
  private params: AccelTiltParams;
  private readonly q: Quat = [1, 0, 0, 0];
  private readonly rate: Vec3 = [0, 0, 0];
  /** Low-passed accelerometer, m/s². */
  private readonly accLp: Vec3 = [0, 0, 0];
  private initialised = false;
  /** Sample period the gain was derived for, s. */
  private setupDt = NaN;
  /** Low-pass gain per sample, dt / (τ + dt). */
  private gain = 1;

  constructor(params?: Partial<AccelTiltParams>) {
    this.params = checkParams(mergeParams(DEFAULT_ACCEL_TILT_PARAMS, params, this.name));
  }

  update(gyr: Readonly<Vec3>, acc: Readonly<Vec3>, _mag: Readonly<Vec3> | null, dt: number): void {
    if (vec3IsFinite(gyr)) vec3Copy(gyr, this.rate);
    if (!vec3IsFinite(acc) || !(vec3Norm(acc) > 0)) return;
    if (!this.initialised) {
      vec3Copy(acc, this.accLp);
      this.initialised = true;
    } else if (dt > 0 && Number.isFinite(dt)) {
      if (dt !== this.setupDt) this.setup(dt);
      const k = this.gain;
      this.accLp[0] += k * (acc[0] - this.accLp[0]);
      this.accLp[1] += k * (acc[1] - this.accLp[1]);
      this.accLp[2] += k * (acc[2] - this.accLp[2]);
    }
    quatFromAccMag(this.accLp, null, this.q);
  }

  getQuat(out: Quat = [1, 0, 0, 0]): Quat {
    return quatCopy(this.q, out);
  }

  getRate(out: Vec3 = [0, 0, 0]): Vec3 {
    return vec3Copy(this.rate, out);
  }

  reset(): void {
    quatIdentity(this.q);
    vec3Set(this.rate, 0, 0, 0);
    vec3Set(this.accLp, 0, 0, 0);
    this.initialised = false;
  }

  getState(): { q: number[]; rate: number[]; accLp: number[]; initialised: boolean } {
    return { q: [...this.q], rate: [...this.rate], accLp: [...this.accLp], initialised: this.initialised };
  }

  setState(state: object): void {
    const q = stateArray(state, 'q', 4);
    const rate = stateArray(state, 'rate', 3);
    const accLp = stateArray(state, 'accLp', 3);
    const initialised = stateBoolean(state, 'initialised');
    quatCopy(q as Quat, this.q);
    vec3Copy(rate as Vec3, this.rate);
    vec3Copy(accLp as Vec3, this.accLp);
    this.initialised = initialised;
  }

  getParams(): AccelTiltParams {
    return { ...this.params };
  }

  setParams(params: object): void {
    this.params = checkParams(mergeParams(this.params, params, this.name));
    this.setupDt = NaN;
  }

  getFlags(): FilterFlags {
    return {};
  }

  /** Derives the low-pass gain for sample period `dt` s. */
  private setup(dt: number): void {
    this.gain = dt / (this.params.tau + dt);
    this.setupDt = dt;
  }
}

function checkParams(p: AccelTiltParams): AccelTiltParams {
  checkOption(p.tau >= 0, 'tau', 'must be ≥ 0 s');
  return p;
}
