/**
 * Gyro dead reckoning (the course's gyro-only quaternion): `q ← q ⊗ exp(ω·dt)`, exact for a
 * constant rate over each step. Drifts with the gyro bias; no accelerometer correction.
 */
import { quatCopy, quatFromAccMag, quatIdentity, quatIntegrateGyro, type Quat } from '../math/quat.js';
import { vec3Copy, vec3IsFinite, vec3Norm, vec3Set, type Vec3 } from '../math/vec3.js';
import type { FilterFlags, OrientationFilter } from './orientation-filter.js';
import { mergeParams, stateArray, stateBoolean } from './filter-validation.js';

/** Params of {@link GyroIntegrator}. */
export interface GyroIntegratorParams {
  /** Start from the tilt of the first valid accelerometer sample (yaw 0) instead of the identity; boolean, default true. */
  initFromAcc: boolean;
}

export const DEFAULT_GYRO_INTEGRATOR_PARAMS: Readonly<GyroIntegratorParams> = Object.freeze({ initFromAcc: true });

/** Gyro-only orientation (registry name `'gyro'`). */
export class GyroIntegrator implements OrientationFilter {
  readonly name = 'gyro';
  readonly usesMag = false;
  private params: GyroIntegratorParams;
  private readonly q: Quat = [1, 0, 0, 0];
  private readonly rate: Vec3 = [0, 0, 0];
  private initialised = false;

  constructor(params?: Partial<GyroIntegratorParams>) {
    this.params = mergeParams(DEFAULT_GYRO_INTEGRATOR_PARAMS, params, this.name);
  }

  update(gyr: Readonly<Vec3>, acc: Readonly<Vec3>, _mag: Readonly<Vec3> | null, dt: number): void {
    if (!this.initialised && this.params.initFromAcc) {
      if (vec3IsFinite(acc) && vec3Norm(acc) > 0) {
        quatFromAccMag(acc, null, this.q);
        this.initialised = true;
        // This sample's rate covers the interval before the pose just measured.
        return;
      }
    }
    if (!(dt > 0) || !Number.isFinite(dt) || !vec3IsFinite(gyr)) return;
    vec3Copy(gyr, this.rate);
    quatIntegrateGyro(this.q, gyr, dt, this.q);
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
    this.initialised = false;
  }

  getState(): { q: number[]; rate: number[]; initialised: boolean } {
    return { q: [...this.q], rate: [...this.rate], initialised: this.initialised };
  }

  setState(state: object): void {
    const q = stateArray(state, 'q', 4);
    const rate = stateArray(state, 'rate', 3);
    const initialised = stateBoolean(state, 'initialised');
    quatCopy(q as Quat, this.q);
    vec3Copy(rate as Vec3, this.rate);
    this.initialised = initialised;
  }

  getParams(): GyroIntegratorParams {
    return { ...this.params };
  }

  setParams(params: object): void {
    this.params = mergeParams(this.params, params, this.name);
  }

  getFlags(): FilterFlags {
    return {};
  }
}
