/**
 * Accelerometer tilt only (the course's `EA` output): the orientation whose up axis is the
 * measured specific force, heading fixed at yaw 0 (z-y'-x''). Wrong under linear acceleration
 * by design; the gyro only feeds `getRate` for prediction.
 */
import { quatFromAccMag } from '../math/quat.js';
import { vec3Copy, vec3IsFinite, vec3IsFiniteNonZero, vec3Set, type Vec3 } from '../math/vec3.js';
import { checkOption } from '../errors.js';
import type { FilterFlags, OrientationFilter } from './orientation-filter.js';
import { mergeParams } from './filter-validation.js';
import { QuaternionFilterBase } from './quaternion-filter-base.js';

/** Params of {@link AccelTilt}. */
export interface AccelTiltParams {
  /** Time constant of a first-order low-pass on the accelerometer before the tilt, s, ≥ 0; default 0 (raw). */
  tau: number;
}

export const DEFAULT_ACCEL_TILT_PARAMS: Readonly<AccelTiltParams> = Object.freeze({ tau: 0 });

/** Accelerometer-only tilt (registry name `'accel-tilt'`). */
/** Init stage 1 once the low-pass has its first sample. */
export class AccelTilt extends QuaternionFilterBase implements OrientationFilter {
  readonly name = 'accel-tilt';
  readonly usesMag = false;
  private params: AccelTiltParams;
  /** Low-passed accelerometer, m/s². */
  private readonly accLp: Vec3 = [0, 0, 0];
  /** Sample period the gain was derived for, s. */
  private setupDt = NaN;
  /** Low-pass gain per sample, dt / (τ + dt). */
  private gain = 1;

  constructor(params?: Partial<AccelTiltParams>) {
    super();
    this.params = checkParams(mergeParams(DEFAULT_ACCEL_TILT_PARAMS, params, this.name));
  }

  update(gyr: Readonly<Vec3>, acc: Readonly<Vec3>, _mag: Readonly<Vec3> | null, dt: number): void {
    if (vec3IsFinite(gyr)) vec3Copy(gyr, this.rate);
    if (!vec3IsFiniteNonZero(acc)) return;
    if (this.stage === 0) {
      vec3Copy(acc, this.accLp);
      this.stage = 1;
    } else if (dt > 0 && Number.isFinite(dt)) {
      if (dt !== this.setupDt) this.setup(dt);
      const k = this.gain;
      this.accLp[0] += k * (acc[0] - this.accLp[0]);
      this.accLp[1] += k * (acc[1] - this.accLp[1]);
      this.accLp[2] += k * (acc[2] - this.accLp[2]);
    }
    quatFromAccMag(this.accLp, null, this.q);
  }

  override reset(): void {
    super.reset();
    vec3Set(this.accLp, 0, 0, 0);
  }

  getState(): { q: number[]; rate: number[]; accLp: number[]; initialised: boolean } {
    return this.saveState({ accLp: [...this.accLp] });
  }

  setState(state: object): void {
    const [accLp] = this.loadState(state, 'accLp');
    vec3Copy(accLp, this.accLp);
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
