/**
 * Gyro dead reckoning (the course's gyro-only quaternion): `q ← q ⊗ exp(ω·dt)`, exact for a
 * constant rate over each step. Drifts with the gyro bias; no accelerometer correction.
 */
import { quatIntegrateGyro } from '../math/quat.js';
import { vec3Copy, vec3IsFinite, vec3IsFiniteNonZero, type Vec3 } from '../math/vec3.js';
import type { FilterFlags, OrientationFilter } from './orientation-filter.js';
import { mergeParams } from './filter-validation.js';
import { QuaternionFilterBase } from './quaternion-filter-base.js';

/** Params of {@link GyroIntegrator}. */
export interface GyroIntegratorParams {
  /** Start from the tilt of the first valid accelerometer sample (yaw 0) instead of the identity; boolean, default true. */
  initFromAcc: boolean;
}

export const DEFAULT_GYRO_INTEGRATOR_PARAMS: Readonly<GyroIntegratorParams> = Object.freeze({ initFromAcc: true });

/** Gyro-only orientation (registry name `'gyro'`). */
export class GyroIntegrator extends QuaternionFilterBase implements OrientationFilter {
  readonly name = 'gyro';
  readonly usesMag = false;
  private params: GyroIntegratorParams;

  constructor(params?: Partial<GyroIntegratorParams>) {
    super();
    this.params = mergeParams(DEFAULT_GYRO_INTEGRATOR_PARAMS, params, this.name);
  }

  update(gyr: Readonly<Vec3>, acc: Readonly<Vec3>, _mag: Readonly<Vec3> | null, dt: number): void {
    if (this.params.initFromAcc && vec3IsFiniteNonZero(acc) && this.initialise(acc, null)) return;
    if (!(dt > 0) || !Number.isFinite(dt) || !vec3IsFinite(gyr)) return;
    vec3Copy(gyr, this.rate);
    quatIntegrateGyro(this.q, gyr, dt, this.q);
  }

  getState(): { q: number[]; rate: number[]; initialised: boolean } {
    return this.saveState({});
  }

  setState(state: object): void {
    this.loadState(state);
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
