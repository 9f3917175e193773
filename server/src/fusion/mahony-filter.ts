/**
 * Mahony's explicit complementary filter (R. Mahony, T. Hamel, J.-M. Pflimlin, "Nonlinear
 * complementary filters on the special orthogonal group", IEEE TAC 2008), 6D and 9D in one class:
 * the correction ω_mes = Σ v_i × v̂_i (measured × predicted sensor-frame directions: up, and the
 * magnetic field reduced to north/up) drives ω = ω_gyr + b̂ + Kp·ω_mes, with the bias integral
 * b̂ += Ki·ω_mes·dt; the orientation integrates ω exactly over each step (gyro part first, then
 * the correction evaluated at the gyro-predicted pose).
 */
import { quatIntegrateGyro, quatRotate, quatRotateInverse } from '../math/quat.js';
import { vec3Copy, vec3IsFinite, vec3Norm, vec3Set, type Vec3 } from '../math/vec3.js';
import { checkOption } from '../errors.js';
import type { FilterFlags, OrientationFilter } from './orientation-filter.js';
import { mergeParams } from './filter-validation.js';
import { QuaternionFilterBase } from './quaternion-filter-base.js';

/** Params of {@link MahonyFilter}. */
export interface MahonyParams {
  /** Proportional gain Kp, rad/s per unit direction error, ≥ 0; default 0.2 (best mean of 9D and 6D over Kp 0.05–1 on the bundled BROAD trials). */
  kp: number;
  /** Integral (gyro bias) gain Ki, rad/s² per unit direction error, ≥ 0; 0 disables and clears the bias; default 0.002. */
  ki: number;
  /** Use the magnetometer when a sample has one (9D); false runs 6D; default true. */
  useMag: boolean;
}

export const DEFAULT_MAHONY_PARAMS: Readonly<MahonyParams> = Object.freeze({ kp: 0.2, ki: 0.002, useMag: true });

const UP: Readonly<Vec3> = Object.freeze([0, 0, 1]) as Readonly<Vec3>;
const predUp: Vec3 = [0, 0, 0];
const predField: Vec3 = [0, 0, 0];
const fieldEarth: Vec3 = [0, 0, 0];
const fieldRef: Vec3 = [0, 0, 0];
const omega: Vec3 = [0, 0, 0];

/** Mahony explicit complementary filter (registry name `'mahony'`). */
export class MahonyFilter extends QuaternionFilterBase implements OrientationFilter {
  readonly name = 'mahony';
  private params: MahonyParams;
  /** Bias integral b̂ added to the gyro, rad/s (the gyro bias estimate is −b̂). */
  private readonly integral: Vec3 = [0, 0, 0];

  constructor(params?: Partial<MahonyParams>) {
    super();
    this.params = checkParams(mergeParams(DEFAULT_MAHONY_PARAMS, params, this.name));
  }

  get usesMag(): boolean {
    return this.params.useMag;
  }

  update(gyr: Readonly<Vec3>, acc: Readonly<Vec3>, mag: Readonly<Vec3> | null, dt: number): void {
    const an = vec3Norm(acc);
    const accOk = vec3IsFinite(acc) && an > 0;
    const mn = mag === null ? 0 : vec3Norm(mag);
    const magOk = this.params.useMag && mag !== null && vec3IsFinite(mag) && mn > 0;
    if (accOk && this.initialise(acc, magOk ? mag : null)) return;
    if (this.stage === 0 || !(dt > 0) || !Number.isFinite(dt) || !vec3IsFinite(gyr)) return;
    // Gyro step with the bias integral first, so this sample's acc/mag are compared with the pose
    // at their own time (compared with the previous pose, the estimate settles one step ahead).
    vec3Set(this.rate, gyr[0] + this.integral[0], gyr[1] + this.integral[1], gyr[2] + this.integral[2]);
    quatIntegrateGyro(this.q, this.rate, dt, this.q);
    if (!accOk) return;
    quatRotateInverse(this.q, UP, predUp);
    const ax = acc[0] / an, ay = acc[1] / an, az = acc[2] / an;
    let ex = ay * predUp[2] - az * predUp[1];
    let ey = az * predUp[0] - ax * predUp[2];
    let ez = ax * predUp[1] - ay * predUp[0];
    if (magOk) {
      const mx = mag[0] / mn, my = mag[1] / mn, mz = mag[2] / mn;
      vec3Set(fieldEarth, mx, my, mz);
      quatRotate(this.q, fieldEarth, fieldEarth);
      vec3Set(fieldRef, 0, Math.sqrt(fieldEarth[0] * fieldEarth[0] + fieldEarth[1] * fieldEarth[1]), fieldEarth[2]);
      quatRotateInverse(this.q, fieldRef, predField);
      ex += my * predField[2] - mz * predField[1];
      ey += mz * predField[0] - mx * predField[2];
      ez += mx * predField[1] - my * predField[0];
    }
    const { kp, ki } = this.params;
    if (ki > 0) {
      this.integral[0] += ki * ex * dt;
      this.integral[1] += ki * ey * dt;
      this.integral[2] += ki * ez * dt;
    } else {
      vec3Set(this.integral, 0, 0, 0);
    }
    vec3Set(omega, kp * ex, kp * ey, kp * ez);
    quatIntegrateGyro(this.q, omega, dt, this.q);
  }

  override reset(): void {
    super.reset();
    vec3Set(this.integral, 0, 0, 0);
  }

  getState(): { q: number[]; rate: number[]; integral: number[]; tiltInitialised: boolean; headingInitialised: boolean } {
    return this.saveStagedState({ integral: [...this.integral] });
  }

  setState(state: object): void {
    const [integral] = this.loadStagedState(state, 'integral');
    vec3Copy(integral, this.integral);
  }

  getParams(): MahonyParams {
    return { ...this.params };
  }

  setParams(params: object): void {
    this.params = checkParams(mergeParams(this.params, params, this.name));
  }

  /** The gyro bias estimate is the negated integral term. */
  getFlags(): FilterFlags {
    return { bias: [-this.integral[0], -this.integral[1], -this.integral[2]] };
  }
}

function checkParams(p: MahonyParams): MahonyParams {
  checkOption(p.kp >= 0, 'kp', 'must be ≥ 0 rad/s');
  checkOption(p.ki >= 0, 'ki', 'must be ≥ 0 rad/s²');
  return p;
}
