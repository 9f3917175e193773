/**
 * Online gyroscope scale-factor estimate, in the spirit of VQF's in-motion bias estimate: a 3-state
 * Kalman filter on the per-axis scale errors s (ω_measured − b = (1 + s) ⊙ ω, sensor frame). The
 * horizontal inclination correction the accelerometer demands is read, as VQF reads it for the
 * bias, as the earth-frame drift of the integrated rate; what the bias estimate leaves of it (its
 * residual) is modelled as LP(R·diag(ω))·s, with R the sensor-to-earth rotation and LP the same
 * low-pass as the accelerometer's (τ_acc, in the almost-inertial frame), so a constant drift is the
 * bias's and only the part that follows the rate itself is scale. Per axis, not one common scale:
 * the MPU-9250's sensitivity tolerance (±3 %) is per axis, and a common scale is the special case.
 * An axis held vertical (yaw) gives no tilt drift and is not observed: its variance stays.
 *
 * Observed only while rotating faster than `minRate` and while the accelerometer low-passed in the
 * almost-inertial frame (what the correction is taken from) has the norm of g: accelerations that
 * average out there do not bias the measurement, a sustained one does. At a reduced rate: per
 * sample only the rate is summed; every `updatePeriod` s the mean rate goes through the
 * low-passes and the Kalman step. A random walk with a long forgetting time keeps it slow, and the
 * estimate is clipped to the sensor's tolerance.
 */
import type { Quat } from '../math/quat.js';
import type { Vec3 } from '../math/vec3.js';
import { ButterworthLowpass, type ButterworthLowpassState } from './butterworth-lowpass.js';
import { ImuError } from '../errors.js';
import { doubleArray, doubleZeros } from './double-elements.js';

/** Settings in SI units (scale errors as fractions: 0.01 = 1 %). */
export interface GyroScaleParams {
  /** Low-pass time constant matching the accelerometer's (VQF `tauAcc`), s. */
  tauAcc: number;
  /** Initial standard deviation of each axis's scale error (fraction). */
  sigmaInit: number;
  /** Time in which, without observations, the standard deviation grows from 0 to 0.1 % (random walk), s. */
  forgettingTime: number;
  /**
   * Noise density of the drift-rate measurement at τ_acc = 3 s, rad/s·√s (larger: slower, less fit
   * to accelerations); scaled by 3 s / τ_acc, as the accelerations a shorter low-pass lets through
   * tilt the correction by as much in a shorter time.
   */
  rateNoise: number;
  /** Observed only while the bias-removed rate exceeds this, rad/s. */
  minRate: number;
  /** Observed only while the norm of the accelerometer low-passed in the almost-inertial frame is within this of g, m/s². */
  maxAccDev: number;
  /** The estimate is clipped to ±clip per axis (fraction). */
  clip: number;
  /**
   * Time between two measurement updates, s: the rate is averaged over it, and the low-passes of
   * R·diag(ω) and the Kalman step run once per period (the tilt drift they follow is 3 s slow).
   */
  updatePeriod: number;
}

/** Defaults: ±3 % clip (MPU-9250 sensitivity tolerance), 1 % initial uncertainty, slow random walk. */
export const DEFAULT_GYRO_SCALE_PARAMS: Readonly<GyroScaleParams> = Object.freeze({
  tauAcc: 3,
  sigmaInit: 0.01,
  forgettingTime: 1000,
  rateNoise: (5 * Math.PI) / 180,
  minRate: (50 * Math.PI) / 180,
  maxAccDev: 0.5,
  clip: 0.03,
  updatePeriod: 0.05,
});

/** JSON state of a {@link GyroScaleEstimator}. */
export interface GyroScaleState {
  /** Scale error per axis (fraction). */
  scale: number[];
  /** Covariance, row-major 3×3, fraction². */
  p: number[];
  /** Time since the last measurement update, s. */
  sinceUpdate: number;
  /** Sum of the rates since the last update, rad/s (absent in states from before it: 0). */
  rateSum?: number[];
  /** Samples summed (absent: 0). */
  count?: number;
  /** Norm of the low-passed accelerometer at the last sample, m/s² (absent: 0). */
  accLpNorm?: number;
  /** Low-passes of rows 0 and 1 of R·diag(ω). */
  hFilter: ButterworthLowpassState[];
}

/** Standard gravity, m/s². */
const G = 9.80665;

// Indices into GyroScaleEstimator.k: derived coefficients and per-sample scalars (doubles, see double-elements.ts).
const P0 = 0, V = 1, W_DENSITY = 2, MIN_RATE2 = 3, MAX_ACC_DEV = 4, CLIP = 5, WV = 6, SLOTS = 7;
/** Indices into {@link GyroScaleEstimator.input}. */
export const IN_TIME = 0, IN_COUNT = 1, IN_SX = 2, IN_SY = 3, IN_SZ = 4, IN_ACC_NORM = 5, IN_BLOCK = 6;
const IN_SLOTS = 7;
/** τ_acc the measurement noise is given at, s. */
const NOISE_TAU = 3;

export class GyroScaleEstimator {
  /** Scale error per axis (fraction): the gyro reads (1 + scale) times the rate. */
  readonly scale: Vec3 = doubleArray(0, 0, 0);
  /** 1 / (1 + scale) per axis: what the bias-removed rate is multiplied by. */
  readonly gain: Vec3 = doubleArray(1, 1, 1);
  /**
   * The block's sums, written by the caller on every sample (VqfFilter.updateAcc, inline: a call
   * per sample cost more than these stores): [IN_TIME] s, [IN_COUNT] samples, [IN_SX..IN_SZ] the applied rate, rad/s;
   * [IN_ACC_NORM] the norm of the accelerometer low-passed in the almost-inertial frame, m/s², at
   * the block's last sample; [IN_BLOCK] (read only) the samples per block: {@link update} is due
   * when the count reaches it. An array, not arguments: a number argument of a call V8 does not
   * inline is boxed.
   */
  readonly input: number[] = doubleZeros(IN_SLOTS);
  private readonly p = doubleZeros(9);
  private readonly k = doubleZeros(SLOTS);
  /** Low-pass of [R·diag(ω)] rows 0 and 1 (6 channels as two 3-channel filters: step3 is unrolled). */
  private readonly h0Filter: ButterworthLowpass;
  private readonly h1Filter: ButterworthLowpass;
  // scratch (plain arrays, as ButterworthLowpass.step3's other callers pass)
  private readonly h0: number[] = doubleArray(0, 0, 0);
  private readonly h1: number[] = doubleArray(0, 0, 0);

  /** `dt`: sample period, s. */
  constructor(params: Readonly<GyroScaleParams>, dt: number) {
    this.h0Filter = new ButterworthLowpass(3, params.tauAcc, params.updatePeriod);
    this.h1Filter = new ButterworthLowpass(3, params.tauAcc, params.updatePeriod);
    this.configure(params, dt);
    this.resetCovariance();
  }

  /** New settings and/or sample period `dt` s. */
  configure(params: Readonly<GyroScaleParams>, dt: number): void {
    const k = this.k;
    // Samples per update: the low-passes then step at that many times dt.
    const block = Math.max(1, Math.round(params.updatePeriod / dt));
    this.input[IN_BLOCK] = block;
    this.h0Filter.configure(params.tauAcc, block * dt);
    this.h1Filter.configure(params.tauAcc, block * dt);
    k[P0] = params.sigmaInit * params.sigmaInit;
    // Random walk per second: (0.1 %)² over forgettingTime.
    k[V] = 1e-6 / params.forgettingTime;
    const rn = params.tauAcc > 0 ? (params.rateNoise * NOISE_TAU) / params.tauAcc : params.rateNoise;
    k[W_DENSITY] = rn * rn;
    k[MIN_RATE2] = params.minRate * params.minRate;
    k[MAX_ACC_DEV] = params.maxAccDev;
    k[CLIP] = params.clip;
  }

  /** Standard deviation of the estimate, fraction (largest diagonal element). */
  get sigma(): number {
    const p = this.p;
    const m = p[0] > p[4] ? p[0] : p[4];
    return Math.sqrt(m > p[8] ? m : p[8]);
  }

  /**
   * The block's step, once its count has reached the block size: the mean rate through the
   * low-passes, the prediction and (gates passed) the measurement update; the sums start again.
   * `q6`: current 6D orientation; `residual`: what the bias update left of the horizontal
   * drift-rate measurement (earth x, y), rad/s, valid when `inMotion` (the bias estimator ran its
   * in-motion update this sample).
   */
  update(q6: Readonly<Quat>, residual: Readonly<Vec3>, inMotion: boolean): void {
    const k = this.k, inp = this.input;
    const inv = 1 / inp[IN_COUNT];
    const gx = inp[IN_SX] * inv, gy = inp[IN_SY] * inv, gz = inp[IN_SZ] * inv;
    const since = inp[IN_TIME];
    const accLpNorm = inp[IN_ACC_NORM];
    this.clearBlock();
    const w = q6[0], x = q6[1], y = q6[2], z = q6[3];
    // Rows 0 and 1 of R (sensor to earth) times diag(mean ω), low-passed like the accelerometer.
    const h0 = this.h0, h1 = this.h1;
    h0[0] = (1 - 2 * (y * y + z * z)) * gx;
    h0[1] = 2 * (x * y - w * z) * gy;
    h0[2] = 2 * (x * z + w * y) * gz;
    h1[0] = 2 * (x * y + w * z) * gx;
    h1[1] = (1 - 2 * (x * x + z * z)) * gy;
    h1[2] = 2 * (y * z - w * x) * gz;
    this.h0Filter.step3(h0, h0);
    this.h1Filter.step3(h1, h1);
    const p = this.p;
    // Prediction over `since`: the scale may wander; the uncertainty never grows beyond its initial value.
    const v = k[V] * since;
    if (p[0] < k[P0]) p[0] += v;
    if (p[4] < k[P0]) p[4] += v;
    if (p[8] < k[P0]) p[8] += v;
    if (!(inMotion === true && gx * gx + gy * gy + gz * gz > k[MIN_RATE2] && accLpNorm > G - k[MAX_ACC_DEV] && accLpNorm < G + k[MAX_ACC_DEV])) return;
    k[WV] = k[W_DENSITY] / since;
    this.correct(residual);
  }

  /**
   * Measurement update with innovation `residual` (earth x, y) rad/s, H = the low-passed rows,
   * noise variance k[WV] each. The residual is the innovation: the applied rate has the current
   * estimate removed, so what the estimate explains is already gone from it.
   */
  private correct(residual: Readonly<Vec3>): void {
    const e0 = residual[0], e1 = residual[1], wv = this.k[WV];
    const h = this.h0, g = this.h1, p = this.p;
    const a0 = h[0], a1 = h[1], a2 = h[2], b0 = g[0], b1 = g[1], b2 = g[2];
    // c = P Hᵀ (columns for the two rows), S = H P Hᵀ + wv I.
    const ca0 = p[0] * a0 + p[1] * a1 + p[2] * a2, ca1 = p[1] * a0 + p[4] * a1 + p[5] * a2, ca2 = p[2] * a0 + p[5] * a1 + p[8] * a2;
    const cb0 = p[0] * b0 + p[1] * b1 + p[2] * b2, cb1 = p[1] * b0 + p[4] * b1 + p[5] * b2, cb2 = p[2] * b0 + p[5] * b1 + p[8] * b2;
    const s00 = a0 * ca0 + a1 * ca1 + a2 * ca2 + wv;
    const s01 = a0 * cb0 + a1 * cb1 + a2 * cb2;
    const s11 = b0 * cb0 + b1 * cb1 + b2 * cb2 + wv;
    const det = s00 * s11 - s01 * s01;
    if (!(det > 0 && det < Infinity)) return;
    const id = 1 / det;
    const i00 = s11 * id, i01 = -s01 * id, i11 = s00 * id;
    const u0 = i00 * e0 + i01 * e1, u1 = i01 * e0 + i11 * e1;
    const clip = this.k[CLIP];
    const s = this.scale, gain = this.gain;
    for (let i = 0; i < 3; i++) {
      const ci0 = i === 0 ? ca0 : i === 1 ? ca1 : ca2;
      const ci1 = i === 0 ? cb0 : i === 1 ? cb1 : cb2;
      const n = s[i] + ci0 * u0 + ci1 * u1;
      const c = n > clip ? clip : n < -clip ? -clip : n;
      s[i] = c;
      gain[i] = 1 / (1 + c);
    }
    // P −= C S⁻¹ Cᵀ with C = [ca cb].
    const da0 = i00 * ca0 + i01 * cb0, db0 = i01 * ca0 + i11 * cb0;
    const da1 = i00 * ca1 + i01 * cb1, db1 = i01 * ca1 + i11 * cb1;
    const da2 = i00 * ca2 + i01 * cb2, db2 = i01 * ca2 + i11 * cb2;
    const q00 = p[0] - (da0 * ca0 + db0 * cb0), q01 = p[1] - (da0 * ca1 + db0 * cb1), q02 = p[2] - (da0 * ca2 + db0 * cb2);
    const q11 = p[4] - (da1 * ca1 + db1 * cb1), q12 = p[5] - (da1 * ca2 + db1 * cb2), q22 = p[8] - (da2 * ca2 + db2 * cb2);
    p[0] = q00; p[1] = q01; p[2] = q02; p[3] = q01; p[4] = q11; p[5] = q12; p[6] = q02; p[7] = q12; p[8] = q22;
  }

  private clearBlock(): void {
    const inp = this.input;
    inp[IN_TIME] = 0;
    inp[IN_COUNT] = 0;
    inp[IN_SX] = 0;
    inp[IN_SY] = 0;
    inp[IN_SZ] = 0;
  }

  private resetCovariance(): void {
    this.p.fill(0);
    this.p[0] = this.p[4] = this.p[8] = this.k[P0];
  }

  reset(): void {
    this.scale.fill(0);
    this.gain.fill(1);
    this.resetCovariance();
    this.h0Filter.reset();
    this.h1Filter.reset();
    this.clearBlock();
    this.input[IN_ACC_NORM] = 0;
  }

  getState(): GyroScaleState {
    return {
      scale: [...this.scale],
      p: [...this.p],
      sinceUpdate: this.input[IN_TIME],
      rateSum: [this.input[IN_SX], this.input[IN_SY], this.input[IN_SZ]],
      count: this.input[IN_COUNT],
      accLpNorm: this.input[IN_ACC_NORM],
      hFilter: [this.h0Filter.getState(), this.h1Filter.getState()],
    };
  }

  setState(s: GyroScaleState): void {
    const finite = (a: unknown, n: number): a is number[] => Array.isArray(a) && a.length === n && a.every((v) => Number.isFinite(v));
    if (!s || !finite(s.scale, 3) || !finite(s.p, 9) || !Number.isFinite(s.sinceUpdate) || !Array.isArray(s.hFilter) || s.hFilter.length !== 2) {
      throw new ImuError('IMU_ERR_BAD_OPTION', "option 'state': gyro scale state is malformed", { option: 'state' });
    }
    this.h0Filter.setState(s.hFilter[0]);
    this.h1Filter.setState(s.hFilter[1]);
    const clip = this.k[CLIP];
    for (let i = 0; i < 3; i++) {
      const c = Math.max(-clip, Math.min(clip, s.scale[i]));
      this.scale[i] = c;
      this.gain[i] = 1 / (1 + c);
    }
    for (let i = 0; i < 9; i++) this.p[i] = s.p[i];
    const inp = this.input;
    inp[IN_TIME] = s.sinceUpdate;
    const rs = Array.isArray(s.rateSum) && s.rateSum.length === 3 && s.rateSum.every((v) => Number.isFinite(v)) ? s.rateSum : [0, 0, 0];
    inp[IN_SX] = rs[0];
    inp[IN_SY] = rs[1];
    inp[IN_SZ] = rs[2];
    inp[IN_COUNT] = Number.isFinite(s.count) ? (s.count as number) : 0;
    inp[IN_ACC_NORM] = Number.isFinite(s.accLpNorm) ? (s.accLpNorm as number) : 0;
  }
}
