/**
 * The course's quaternion complementary filter (6D): integrate the gyro, then rotate the estimate
 * so the earth-frame accelerometer vector moves toward up by a fraction (1 − α) of the angle
 * between them, about the (horizontal) axis perpendicular to both. α = τ / (τ + dt) per sample,
 * so the blend does not depend on the sample rate.
 */
import { quatIntegrateGyro, quatMultiply, quatFromRotationVector, quatRotate, type Quat } from '../math/quat.js';
import { vec3Copy, vec3IsFinite, vec3IsFiniteNonZero, vec3Set, type Vec3 } from '../math/vec3.js';
import { checkOption } from '../errors.js';
import type { FilterFlags, OrientationFilter } from './orientation-filter.js';
import { mergeParams } from './filter-validation.js';
import { QuaternionFilterBase } from './quaternion-filter-base.js';

/** Params of {@link ComplementaryFilter}. */
export interface ComplementaryParams {
  /**
   * Time constant of the accelerometer correction, s, > 0; default 10 (α ≈ 0.99965 at 285.7 Hz),
   * the best of 1, 3, 10 and 30 s on the bundled BROAD trials: shorter τ follows linear acceleration.
   */
  tau: number;
}

export const DEFAULT_COMPLEMENTARY_PARAMS: Readonly<ComplementaryParams> = Object.freeze({ tau: 10 });

const accEarth: Vec3 = [0, 0, 0];
const corrVec: Vec3 = [0, 0, 0];
const corrQuat: Quat = [1, 0, 0, 0];

/** Quaternion complementary filter (registry name `'complementary'`). */
export class ComplementaryFilter extends QuaternionFilterBase implements OrientationFilter {
  readonly name = 'complementary';
  readonly usesMag = false;
  private params: ComplementaryParams;
  private setupDt = NaN;
  /** 1 − α for the current dt. */
  private accWeight = 0;

  constructor(params?: Partial<ComplementaryParams>) {
    super();
    this.params = checkParams(mergeParams(DEFAULT_COMPLEMENTARY_PARAMS, params, this.name));
  }

  update(gyr: Readonly<Vec3>, acc: Readonly<Vec3>, _mag: Readonly<Vec3> | null, dt: number): void {
    const accOk = vec3IsFiniteNonZero(acc);
    if (this.stage === 0 && (!accOk || this.initialise(acc, null))) return;
    if (!(dt > 0) || !Number.isFinite(dt) || !vec3IsFinite(gyr)) return;
    if (dt !== this.setupDt) this.setup(dt);
    vec3Copy(gyr, this.rate);
    quatIntegrateGyro(this.q, gyr, dt, this.q);
    if (!accOk) return;
    quatRotate(this.q, acc, accEarth);
    const h = Math.sqrt(accEarth[0] * accEarth[0] + accEarth[1] * accEarth[1]);
    const angle = Math.atan2(h, accEarth[2]);
    // Axis accEarth × ẑ = (ay, −ax, 0) / h; straight down has no unique axis, take x.
    if (h > 1e-12) vec3Set(corrVec, accEarth[1] / h, -accEarth[0] / h, 0);
    else vec3Set(corrVec, 1, 0, 0);
    const k = this.accWeight * angle;
    vec3Set(corrVec, corrVec[0] * k, corrVec[1] * k, 0);
    quatFromRotationVector(corrVec, corrQuat);
    quatMultiply(corrQuat, this.q, this.q);
  }

  getState(): { q: number[]; rate: number[]; initialised: boolean } {
    return this.saveState({});
  }

  setState(state: object): void {
    this.loadState(state);
  }

  getParams(): ComplementaryParams {
    return { ...this.params };
  }

  setParams(params: object): void {
    this.params = checkParams(mergeParams(this.params, params, this.name));
    this.setupDt = NaN;
  }

  getFlags(): FilterFlags {
    return {};
  }

  /** Derives 1 − α = dt / (τ + dt) for sample period `dt` s. */
  private setup(dt: number): void {
    this.accWeight = dt / (this.params.tau + dt);
    this.setupDt = dt;
  }
}

function checkParams(p: ComplementaryParams): ComplementaryParams {
  checkOption(p.tau > 0, 'tau', 'must be > 0 s');
  return p;
}
