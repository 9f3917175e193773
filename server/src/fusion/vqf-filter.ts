/**
 * VQF orientation filter (D. Laidig, T. Seel, "VQF: Highly accurate IMU orientation estimation with
 * bias estimation and magnetic disturbance rejection", Information Fusion 91, 2023), written from
 * the paper. The estimate is split into three parts, q = Rz(δ) ⊗ q_acc ⊗ q_gyr:
 * - q_gyr: strapdown integration of the bias-corrected gyro into an almost-inertial frame I;
 * - q_acc: inclination correction from the accelerometer low-passed in I (τ_acc), which averages
 *   out accelerations without the lag a low-pass in the sensor frame would cause;
 * - δ: heading offset from the magnetometer (τ_mag), muted while the field is disturbed.
 * Rest detection and a Kalman bias estimate (at rest and in motion) remove gyro bias.
 */
import type { OrientationFilter, FilterFlags } from './orientation-filter.js';
import { quatMultiply, type Quat } from '../math/quat.js';
import type { Vec3 } from '../math/vec3.js';
import { checkOption, ImuError } from '../errors.js';
import { ButterworthLowpass, type ButterworthLowpassState } from './butterworth-lowpass.js';
import { RestDetector, type RestDetectorConfig, type RestDetectorState } from './rest-detector.js';
import { GyroBiasEstimator, type GyroBiasConfig, type GyroBiasState } from './gyro-bias-estimator.js';
import { MagDisturbanceDetector, type MagDisturbanceConfig, type MagDisturbanceState } from './mag-disturbance.js';
import { gainFromTau } from './first-order-gain.js';

/** VQF parameters; defaults are the paper's except `biasSigmaMotion`. */
export interface VqfParams {
  /** Accelerometer low-pass time constant for inclination, s (default 3). */
  tauAcc: number;
  /** Magnetometer heading time constant, s (default 9). */
  tauMag: number;
  /** Estimate gyro bias during motion (default true). */
  motionBiasEstEnabled: boolean;
  /** Estimate gyro bias at rest (default true). */
  restBiasEstEnabled: boolean;
  /** Detect and reject magnetic disturbances (default true). */
  magDistRejectionEnabled: boolean;
  /** Initial bias uncertainty, °/s (default 0.5). */
  biasSigmaInit: number;
  /** Time for the bias uncertainty to grow by 0.1 °/s without updates, s (default 100). */
  biasForgettingTime: number;
  /** Largest bias magnitude per axis, °/s (default 2). */
  biasClip: number;
  /**
   * Steady bias uncertainty in motion, °/s (default 0.06; the paper's 0.1 lets accelerations during
   * motion move the bias estimate more, which costs inclination on real recordings).
   */
  biasSigmaMotion: number;
  /**
   * `biasSigmaMotion` of a 6D filter (one that has not received a magnetometer sample yet), °/s
   * (default 0.1, the paper's: the smaller 9D value is not chosen for 6D accuracy, see docs/fusion.md).
   */
  biasSigmaMotion6D: number;
  /** Relative weight of the vertical bias pull in motion (default 1e-4). */
  biasVerticalForgettingFactor: number;
  /** Steady bias uncertainty at rest, °/s (default 0.03). */
  biasSigmaRest: number;
  /** Minimum quiet time for rest, s (default 1.5). */
  restMinT: number;
  /** Rest detection low-pass time constant, s (default 0.5). */
  restFilterTau: number;
  /** Rest gyro deviation threshold, °/s (default 2). */
  restThGyr: number;
  /** Rest accelerometer deviation threshold, m/s² (default 0.5). */
  restThAcc: number;
  /** Field norm/dip low-pass time constant, s (default 0.05). */
  magCurrentTau: number;
  /** Field reference time constant, s (default 20). */
  magRefTau: number;
  /** Relative field norm tolerance (default 0.1). */
  magNormTh: number;
  /** Field dip tolerance, ° (default 10). */
  magDipTh: number;
  /** Rotation time before a new steady field is accepted, s (default 20). */
  magNewTime: number;
  /** Same for the first field, s (default 5). */
  magNewFirstTime: number;
  /** Rate above which rotation time counts for a new field, °/s (default 20). */
  magNewMinGyr: number;
  /** Matching time before a field is trusted again, s (default 0.5). */
  magMinUndisturbedTime: number;
  /** Longest full rejection of a disturbed field, s (default 60). */
  magMaxRejectionTime: number;
  /** Gain divisor after the longest rejection (default 2). */
  magRejectionFactor: number;
  /**
   * Deviation: the rejection timer starts at 0, so a field disturbed from the first sample is
   * muted for up to `magMaxRejectionTime` (default true; VQF: false, the timer starts full and such a
   * field corrects at 1/`magRejectionFactor` of the gain).
   */
  magMuteFromStart: boolean;
  /**
   * Deviation: the first field is accepted after `magNewFirstTime` even without rotation
   * (default true; VQF: false, only time rotating faster than `magNewMinGyr` counts).
   */
  magFirstFieldWithoutRotation: boolean;
  /**
   * Deviation: graded magnetometer trust (docs/fusion.md): the heading gain falls continuously with
   * the size of the norm/dip deviation, the unsteadiness of the field heading and recovers over
   * `magTrustRecoveryTime` (default true; VQF: false, gain 0, 1/`magRejectionFactor` or 1).
   */
  magGradedTrust: boolean;
  /** Graded: deviation, as a ratio of `magNormTh`/`magDipTh`, up to which the gain is full (default 0.5). */
  magTrustFullBelow: number;
  /** Graded: deviation ratio from which the field is muted (default 2). */
  magTrustMuteAbove: number;
  /** Graded: spread of the field heading that halves the gain, ° (default 8; 0 = not used). */
  magTrustHeadingSigma: number;
  /** Graded: time constant of the field heading's mean and spread, s (default 1). */
  magTrustHeadingTau: number;
  /** Graded: time for the gain to climb from 0 to full, s (default 1). */
  magTrustRecoveryTime: number;
  /**
   * Graded: gain factor for a field deviating from a reference not yet verified by rotation (the
   * first field, learnt at rest, may include a magnet on the sensor), default 0.5.
   */
  magTrustUnverifiedGain: number;
  /** Graded: deviation ratio from which such a field is muted all the same (default 4). */
  magTrustUnverifiedMuteAbove: number;
  /**
   * How long a magnetometer sample keeps correcting heading on the following IMU samples, s
   * (default 0.05). The device's AK8963 runs at 100 Hz under a 1 kHz IMU: the last sample is held,
   * carried along with the gyro in the almost-inertial frame, so sparse and repeated mag input
   * give the same estimate. 0 uses each sample once.
   */
  magHoldTime: number;
}

export const DEFAULT_VQF_PARAMS: Readonly<VqfParams> = Object.freeze({
  tauAcc: 3,
  tauMag: 9,
  motionBiasEstEnabled: true,
  restBiasEstEnabled: true,
  magDistRejectionEnabled: true,
  biasSigmaInit: 0.5,
  biasForgettingTime: 100,
  biasClip: 2,
  biasSigmaMotion: 0.06,
  biasSigmaMotion6D: 0.1,
  biasVerticalForgettingFactor: 1e-4,
  biasSigmaRest: 0.03,
  restMinT: 1.5,
  restFilterTau: 0.5,
  restThGyr: 2,
  restThAcc: 0.5,
  magCurrentTau: 0.05,
  magRefTau: 20,
  magNormTh: 0.1,
  magDipTh: 10,
  magNewTime: 20,
  magNewFirstTime: 5,
  magNewMinGyr: 20,
  magMinUndisturbedTime: 0.5,
  magMaxRejectionTime: 60,
  magRejectionFactor: 2,
  magMuteFromStart: true,
  magFirstFieldWithoutRotation: true,
  magGradedTrust: true,
  magTrustFullBelow: 0.5,
  magTrustMuteAbove: 2,
  magTrustHeadingSigma: 8,
  magTrustHeadingTau: 1,
  magTrustRecoveryTime: 1,
  magTrustUnverifiedGain: 0.5,
  magTrustUnverifiedMuteAbove: 4,
  magHoldTime: 0.05,
});

/**
 * The parameters of the authors' reference implementation (VQF 2.x defaults): every deviation
 * off. With these and the magnetometer on every sample the filter matches the `vqf` package
 * sample by sample (test/fusion/vqf-golden.test.ts).
 */
export const REFERENCE_VQF_PARAMS: Readonly<VqfParams> = Object.freeze({
  ...DEFAULT_VQF_PARAMS,
  biasSigmaMotion: 0.1,
  biasSigmaMotion6D: 0.1,
  magMuteFromStart: false,
  magFirstFieldWithoutRotation: false,
  magGradedTrust: false,
  magHoldTime: 0,
});

/** JSON state of a {@link VqfFilter}. */
export interface VqfState {
  /** Sample period the coefficients were derived for, s (0 = none yet). */
  dt: number;
  /** Mag sample period the mag coefficients were derived for, s (0 = none yet). */
  magDt: number;
  /** Time since the last mag sample, s. */
  sinceMag: number;
  gyrQuat: number[];
  accQuat: number[];
  /** Last bias-removed rate, rad/s. */
  rate: number[];
  /** Heading offset δ, rad. */
  delta: number;
  /** Start-up heading gain (1/N for the N-th mag sample; 0 once over). */
  kMagInit: number;
  /** Last mag sample in the almost-inertial frame, µT. */
  heldMag: number[];
  /** Whether a magnetometer sample has been received (9D bias settings). */
  magSeen?: boolean;
  /** Age of `heldMag`, s (a large value = none). */
  heldMagAge: number;
  accLp: ButterworthLowpassState;
  rest: RestDetectorState;
  bias: GyroBiasState;
  mag: MagDisturbanceState;
}

const DEG = Math.PI / 180;
/** Longest period filter coefficients are derived for, s: longer gaps would make the discrete designs unstable. */
const MAX_COEFF_DT = 0.1;
/** Relative change of the period that triggers new coefficients. */
const DT_TOLERANCE = 0.01;

const BOOL_PARAMS = new Set(['motionBiasEstEnabled', 'restBiasEstEnabled', 'magDistRejectionEnabled', 'magMuteFromStart', 'magFirstFieldWithoutRotation', 'magGradedTrust']);
const NONNEG_PARAMS = new Set(['magHoldTime', 'magTrustFullBelow', 'magTrustHeadingSigma', 'magTrustHeadingTau', 'magTrustRecoveryTime', 'magTrustUnverifiedGain', 'magTrustUnverifiedMuteAbove', 'magCurrentTau', 'magNewFirstTime', 'magNewMinGyr', 'magMinUndisturbedTime', 'magMaxRejectionTime', 'restMinT', 'biasVerticalForgettingFactor']);

export class VqfFilter implements OrientationFilter {
  readonly name = 'vqf';
  readonly usesMag = true;
  private params: VqfParams;
  private dt = 0;
  private magDt = 0;
  private sinceMag = 0;
  private kMag = 0;
  private readonly gyrQuat: Quat = [1, 0, 0, 0];
  private readonly accQuat: Quat = [1, 0, 0, 0];
  private delta = 0;
  private kMagInit = 1;
  private readonly accLpFilter: ButterworthLowpass;
  private readonly restDetector: RestDetector;
  private readonly biasEstimator: GyroBiasEstimator;
  private readonly magDetector: MagDisturbanceDetector;
  // scratch
  private readonly rate: Vec3 = [0, 0, 0];
  private readonly v: Vec3 = [0, 0, 0];
  private readonly accEarth: Vec3 = [0, 0, 0];
  private readonly q6: Quat = [1, 0, 0, 0];
  private readonly heldMag: Vec3 = [0, 0, 0];
  private heldMagAge = Number.MAX_VALUE;
  private magSeen = false;

  constructor(params: Partial<VqfParams> = {}) {
    this.params = validate({ ...DEFAULT_VQF_PARAMS, ...params });
    const dt0 = 0.01;
    this.accLpFilter = new ButterworthLowpass(3, this.params.tauAcc, dt0);
    this.restDetector = new RestDetector(this.restConfig(), dt0);
    this.biasEstimator = new GyroBiasEstimator(this.biasConfig(), dt0);
    this.magDetector = new MagDisturbanceDetector(this.magConfig(), dt0);
  }

  /** Processes one sample; see {@link OrientationFilter.update}. A non-positive or non-finite `dt` skips it. */
  update(gyr: Readonly<Vec3>, acc: Readonly<Vec3>, mag: Readonly<Vec3> | null, dt: number): void {
    if (!(dt > 0) || dt === Infinity) return;
    const cdt = dt < MAX_COEFF_DT ? dt : MAX_COEFF_DT;
    if (!(Math.abs(cdt - this.dt) <= DT_TOLERANCE * this.dt)) this.setup(cdt);
    this.sinceMag += dt;
    if (Number.isFinite(gyr[0]) && Number.isFinite(gyr[1]) && Number.isFinite(gyr[2])) this.updateGyr(gyr, dt);
    const an = acc[0] * acc[0] + acc[1] * acc[1] + acc[2] * acc[2];
    if (an > 0 && Number.isFinite(an)) this.updateAcc(acc, cdt);
    this.heldMagAge += dt;
    if (mag !== null) {
      const mn = mag[0] * mag[0] + mag[1] * mag[1] + mag[2] * mag[2];
      if (mn > 0 && Number.isFinite(mn)) {
        if (!this.magSeen) {
          this.magSeen = true;
          this.biasEstimator.configure(this.biasConfig(), this.dt);
        }
        rotate(this.gyrQuat, mag, this.heldMag);
        this.heldMagAge = 0;
        this.updateMag(this.heldMag);
        return;
      }
    }
    if (this.heldMagAge > 0 && this.heldMagAge <= this.params.magHoldTime) this.updateMag(this.heldMag);
  }

  /** Derives all coefficients for sample period `dt` s (params and mag period kept). */
  private setup(dt: number): void {
    this.dt = dt;
    const p = this.params;
    this.accLpFilter.configure(p.tauAcc, dt);
    this.restDetector.configure(this.restConfig(), dt);
    this.biasEstimator.configure(this.biasConfig(), dt);
    if (this.magDt > 0) this.setupMag(this.magDt);
  }

  /** Derives the mag coefficients for mag period `magDt` s. */
  private setupMag(magDt: number): void {
    this.magDt = magDt;
    this.kMag = gainFromTau(this.params.tauMag, magDt);
    this.magDetector.configure(this.magConfig(), magDt);
  }

  private updateGyr(gyr: Readonly<Vec3>, dt: number): void {
    this.restDetector.updateGyr(gyr);
    const b = this.biasEstimator.bias;
    const gx = gyr[0] - b[0], gy = gyr[1] - b[1], gz = gyr[2] - b[2];
    this.rate[0] = gx;
    this.rate[1] = gy;
    this.rate[2] = gz;
    const norm2 = gx * gx + gy * gy + gz * gz;
    const h2 = 0.25 * norm2 * dt * dt; // (angle/2)²
    if (!(h2 > 2.5e-25)) return;
    let c: number, s: number;
    if (h2 < 1e-3) {
      // Series of cos h and sin(h)/|ω| (h = angle/2 < 0.032): error < h⁸/8! ≈ 3e-17, no trig per sample.
      c = 1 - h2 * (0.5 - h2 * (1 / 24 - h2 / 720));
      s = 0.5 * dt * (1 - h2 * (1 / 6 - h2 * (1 / 120 - h2 / 5040)));
    } else {
      const norm = Math.sqrt(norm2);
      const h = 0.5 * norm * dt;
      c = Math.cos(h);
      s = Math.sin(h) / norm;
    }
    const dx = s * gx, dy = s * gy, dz = s * gz;
    const q = this.gyrQuat;
    const w = q[0] * c - q[1] * dx - q[2] * dy - q[3] * dz;
    const x = q[0] * dx + q[1] * c + q[2] * dz - q[3] * dy;
    const y = q[0] * dy - q[1] * dz + q[2] * c + q[3] * dx;
    const z = q[0] * dz + q[1] * dy - q[2] * dx + q[3] * c;
    setNormalized(q, w, x, y, z);
  }

  private updateAcc(acc: Readonly<Vec3>, dt: number): void {
    this.restDetector.updateAcc(acc, dt);
    // Low-pass in the almost-inertial frame I, then bring into the 6D earth frame.
    rotate(this.gyrQuat, acc, this.v);
    this.accLpFilter.step(this.v, this.v);
    const ae = this.accEarth;
    rotate(this.accQuat, this.v, ae);
    const n = Math.sqrt(ae[0] * ae[0] + ae[1] * ae[1] + ae[2] * ae[2]);
    if (!(n > 0)) return;
    ae[0] /= n;
    ae[1] /= n;
    ae[2] /= n;
    // Shortest rotation taking the low-passed acc onto earth-up, applied on the earth side of q_acc.
    const cw = Math.sqrt((ae[2] + 1) / 2);
    let cx: number, cy: number;
    if (cw > 1e-6) {
      cx = (0.5 * ae[1]) / cw;
      cy = (-0.5 * ae[0]) / cw;
    } else {
      cx = 1;
      cy = 0;
    }
    const q = this.accQuat;
    const w = cw * q[0] - cx * q[1] - cy * q[2];
    const x = cw * q[1] + cx * q[0] + cy * q[3];
    const y = cw * q[2] - cx * q[3] + cy * q[0];
    const z = cw * q[3] + cx * q[2] - cy * q[1];
    setNormalized(q, w, x, y, z);
    const p = this.params;
    if (p.motionBiasEstEnabled || p.restBiasEstEnabled) {
      this.quat6D(this.q6);
      this.biasEstimator.update(this.q6, ae, this.restDetector.rest, this.restDetector.gyrLp);
    }
  }

  /** Heading correction from a field `magI` µT given in the almost-inertial frame. */
  private updateMag(magI: Readonly<Vec3>): void {
    const magDt = this.sinceMag < MAX_COEFF_DT ? this.sinceMag : MAX_COEFF_DT;
    this.sinceMag = 0;
    if (!(Math.abs(magDt - this.magDt) <= DT_TOLERANCE * this.magDt)) this.setupMag(magDt);
    const me = this.v;
    rotate(this.accQuat, magI, me);
    let k = this.kMag;
    let heading: number;
    if (this.params.magDistRejectionEnabled) {
      this.magDetector.update(me, this.restDetector.gyrLp);
      k *= this.magDetector.gain;
      heading = this.magDetector.heading;
    } else {
      heading = Math.atan2(me[0], me[1]);
    }
    if (me[0] === 0 && me[1] === 0) return; // field straight up or down: no heading information
    // Angles wrapped to (−π, π] by one 2π step (both sums are within (−2π, 2π]), written out: a
    // wrapAngle call V8 does not inline here boxes its argument and result, two allocations per sample.
    let dis = heading - this.delta;
    if (dis > Math.PI) dis -= 2 * Math.PI;
    else if (dis <= -Math.PI) dis += 2 * Math.PI;
    // Fast start: the N-th mag sample gets at least gain 1/N (a running mean) until τ_mag is reached.
    if (this.kMagInit !== 0) {
      if (k < this.kMagInit) k = this.kMagInit;
      this.kMagInit = this.kMagInit / (this.kMagInit + 1);
      if (this.kMagInit * this.params.tauMag < this.magDt) this.kMagInit = 0;
    }
    let delta = this.delta + k * dis;
    if (delta > Math.PI) delta -= 2 * Math.PI;
    else if (delta <= -Math.PI) delta += 2 * Math.PI;
    this.delta = delta;
  }

  /** q_acc ⊗ q_gyr into `out`. */
  private quat6D(out: Quat): Quat {
    return quatMultiply(this.accQuat, this.gyrQuat, out);
  }

  // The outputs are products of unit quaternions (each normalised in its update): unit to rounding, not normalised again.
  getQuat(out: Quat = [1, 0, 0, 0]): Quat {
    this.quat6D(out);
    const c = Math.cos(this.delta / 2);
    const s = Math.sin(this.delta / 2);
    const w = c * out[0] - s * out[3];
    const x = c * out[1] - s * out[2];
    const y = c * out[2] + s * out[1];
    const z = c * out[3] + s * out[0];
    out[0] = w;
    out[1] = x;
    out[2] = y;
    out[3] = z;
    return out;
  }

  /** The estimate without magnetometer heading (δ = 0), `[w, x, y, z]`. */
  getQuat6D(out: Quat = [1, 0, 0, 0]): Quat {
    return this.quat6D(out);
  }

  getRate(out: Vec3 = [0, 0, 0]): Vec3 {
    out[0] = this.rate[0];
    out[1] = this.rate[1];
    out[2] = this.rate[2];
    return out;
  }

  getFlags(): FilterFlags {
    return {
      rest: this.restDetector.rest,
      magDisturbed: this.magDetector.disturbed,
      bias: [...this.biasEstimator.bias],
    };
  }

  /** Bias estimate standard deviation, rad/s. */
  getBiasSigma(): number {
    return this.biasEstimator.sigma;
  }

  reset(): void {
    this.dt = 0;
    this.magDt = 0;
    this.sinceMag = 0;
    this.kMag = 0;
    this.gyrQuat.splice(0, 4, 1, 0, 0, 0);
    this.accQuat.splice(0, 4, 1, 0, 0, 0);
    this.rate.fill(0);
    this.delta = 0;
    this.kMagInit = 1;
    this.heldMag.fill(0);
    this.heldMagAge = Number.MAX_VALUE;
    this.magSeen = false;
    this.biasEstimator.configure(this.biasConfig(), this.dt > 0 ? this.dt : 0.01);
    this.accLpFilter.reset();
    this.restDetector.reset();
    this.biasEstimator.reset();
    this.magDetector.reset();
  }

  getState(): VqfState {
    return {
      dt: this.dt,
      magDt: this.magDt,
      sinceMag: this.sinceMag,
      gyrQuat: [...this.gyrQuat],
      accQuat: [...this.accQuat],
      rate: [...this.rate],
      delta: this.delta,
      kMagInit: this.kMagInit,
      heldMag: [...this.heldMag],
      heldMagAge: this.heldMagAge,
      magSeen: this.magSeen,
      accLp: this.accLpFilter.getState(),
      rest: this.restDetector.getState(),
      bias: this.biasEstimator.getState(),
      mag: this.magDetector.getState(),
    };
  }

  setState(state: object): void {
    const s = state as Partial<VqfState>;
    const quatOk = (q: unknown): q is number[] => Array.isArray(q) && q.length === 4 && q.every((v) => Number.isFinite(v));
    if (!s || !quatOk(s.gyrQuat) || !quatOk(s.accQuat) || !Number.isFinite(s.dt) || !Number.isFinite(s.magDt) || !Number.isFinite(s.delta)) {
      throw new ImuError('IMU_ERR_BAD_OPTION', "option 'state': not a VQF state", { option: 'state' });
    }
    this.accLpFilter.setState(s.accLp as ButterworthLowpassState);
    this.restDetector.setState(s.rest as RestDetectorState);
    this.biasEstimator.setState(s.bias as GyroBiasState);
    this.magDetector.setState(s.mag as MagDisturbanceState);
    for (let i = 0; i < 4; i++) {
      this.gyrQuat[i] = s.gyrQuat[i];
      this.accQuat[i] = s.accQuat[i];
    }
    this.delta = s.delta as number;
    this.kMagInit = Number(s.kMagInit);
    this.sinceMag = Number(s.sinceMag);
    for (let i = 0; i < 3; i++) this.heldMag[i] = Number(s.heldMag?.[i] ?? 0);
    this.heldMagAge = Number.isFinite(s.heldMagAge) ? (s.heldMagAge as number) : Number.MAX_VALUE;
    this.magSeen = s.magSeen === true;
    for (let i = 0; i < 3; i++) this.rate[i] = Number(s.rate?.[i] ?? 0);
    this.magDt = s.magDt as number;
    if ((s.dt as number) > 0) this.setup(s.dt as number);
    else this.dt = 0;
  }

  getParams(): VqfParams {
    return { ...this.params };
  }

  setParams(params: object): void {
    this.params = validate({ ...this.params, ...(params as Partial<VqfParams>) });
    if (this.dt > 0) this.setup(this.dt);
  }

  private restConfig(): RestDetectorConfig {
    const p = this.params;
    return { minT: p.restMinT, filterTau: p.restFilterTau, thGyr: p.restThGyr * DEG, thAcc: p.restThAcc, maxBias: p.biasClip * DEG };
  }

  private biasConfig(): GyroBiasConfig {
    const p = this.params;
    return {
      motion: p.motionBiasEstEnabled,
      rest: p.restBiasEstEnabled,
      tauAcc: p.tauAcc,
      sigmaInit: p.biasSigmaInit * DEG,
      forgettingTime: p.biasForgettingTime,
      clip: p.biasClip * DEG,
      sigmaMotion: (this.magSeen ? p.biasSigmaMotion : p.biasSigmaMotion6D) * DEG,
      verticalForgettingFactor: p.biasVerticalForgettingFactor,
      sigmaRest: p.biasSigmaRest * DEG,
    };
  }

  private magConfig(): MagDisturbanceConfig {
    const p = this.params;
    return {
      currentTau: p.magCurrentTau,
      refTau: p.magRefTau,
      normTh: p.magNormTh,
      dipTh: p.magDipTh * DEG,
      newTime: p.magNewTime,
      newFirstTime: p.magNewFirstTime,
      newMinGyr: p.magNewMinGyr * DEG,
      minUndisturbedTime: p.magMinUndisturbedTime,
      maxRejectionTime: p.magMaxRejectionTime,
      rejectionFactor: p.magRejectionFactor,
      muteFromStart: p.magMuteFromStart,
      firstFieldWithoutRotation: p.magFirstFieldWithoutRotation,
      graded: p.magGradedTrust,
      trustFullBelow: p.magTrustFullBelow,
      trustMuteAbove: p.magTrustMuteAbove,
      trustHeadingSigma: p.magTrustHeadingSigma * DEG,
      trustHeadingTau: p.magTrustHeadingTau,
      trustRecoveryTime: p.magTrustRecoveryTime,
      unverifiedGain: p.magTrustUnverifiedGain,
      unverifiedMuteAbove: p.magTrustUnverifiedMuteAbove,
    };
  }
}

/** Checks every param (known name, type, range); returns them. */
function validate(p: VqfParams): VqfParams {
  for (const key of Object.keys(p)) {
    checkOption(Object.hasOwn(DEFAULT_VQF_PARAMS, key), key, 'unknown VQF parameter');
    const v = (p as unknown as Record<string, unknown>)[key];
    if (BOOL_PARAMS.has(key)) {
      checkOption(typeof v === 'boolean', key, 'must be true or false');
    } else if (NONNEG_PARAMS.has(key)) {
      checkOption(typeof v === 'number' && Number.isFinite(v) && v >= 0, key, 'must be a finite number ≥ 0');
    } else {
      checkOption(typeof v === 'number' && Number.isFinite(v) && v > 0, key, 'must be a finite number > 0');
    }
  }
  checkOption(p.magRejectionFactor >= 1, 'magRejectionFactor', 'must be ≥ 1');
  checkOption(p.magTrustMuteAbove > p.magTrustFullBelow, 'magTrustMuteAbove', 'must be > magTrustFullBelow');
  return p;
}

// setNormalized and rotate stay local on purpose: with math/quat.ts's quatRotate (and a module
// quatSetNormalized) VqfFilter ran at 0.72× the updates/s on BROAD trial 07 (median of 15
// interleaved runs). setNormalized also differs from quatNormalize: it divides by the norm and
// keeps the last good value on a degenerate input, where quatNormalize returns the identity.

/** Sets `q` to the normalised (w, x, y, z); keeps `q` if that is zero or non-finite. */
function setNormalized(q: Quat, w: number, x: number, y: number, z: number): void {
  const n = Math.sqrt(w * w + x * x + y * y + z * z);
  if (!(n > 1e-300) || !Number.isFinite(n)) return;
  q[0] = w / n;
  q[1] = x / n;
  q[2] = y / n;
  q[3] = z / n;
}

/** `q ⊗ v ⊗ q*` into `out` (may alias `v`). */
function rotate(q: Readonly<Quat>, v: Readonly<Vec3>, out: Vec3): void {
  const w = q[0], x = q[1], y = q[2], z = q[3];
  const tx = 2 * (y * v[2] - z * v[1]);
  const ty = 2 * (z * v[0] - x * v[2]);
  const tz = 2 * (x * v[1] - y * v[0]);
  const ox = v[0] + w * tx + (y * tz - z * ty);
  const oy = v[1] + w * ty + (z * tx - x * tz);
  const oz = v[2] + w * tz + (x * ty - y * tx);
  out[0] = ox;
  out[1] = oy;
  out[2] = oz;
}
