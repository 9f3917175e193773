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
import type { Quat } from '../math/quat.js';
import type { Vec3 } from '../math/vec3.js';
import { ImuError } from '../errors.js';
import { ButterworthLowpass, type ButterworthLowpassState } from './butterworth-lowpass.js';
import { RestDetector, type RestDetectorConfig, type RestDetectorState } from './rest-detector.js';
import { GyroBiasEstimator, type GyroBiasConfig, type GyroBiasState } from './gyro-bias-estimator.js';
import { MagDisturbanceDetector, type MagDisturbanceConfig, type MagDisturbanceState } from './mag-disturbance.js';
import { gainFromTau } from './first-order-gain.js';
import { booleanParam, defaultsOf, defineParams, numberParam } from './filter-params.js';
import { FilterBase } from './filter-base.js';
import { doubleArray, doubleZeros } from './double-elements.js';
import { MagHardIronEstimator, type MagHardIronConfig, type MagHardIronState } from './mag-hard-iron.js';
import { DEFAULT_GYRO_SCALE_PARAMS, GyroScaleEstimator, IN_ACC_NORM, IN_BLOCK, IN_COUNT, IN_SX, IN_SY, IN_SZ, IN_TIME, type GyroScaleParams, type GyroScaleState } from './gyro-scale-estimator.js';

/**
 * VQF parameters (unit, default, range and meaning of each: {@link VQF_PARAMS_SPEC}); the defaults
 * are the paper's except `biasSigmaMotion` and the deviations (docs/fusion.md).
 */
export interface VqfParams {
  tauAcc: number;
  tauMag: number;
  motionBiasEstEnabled: boolean;
  restBiasEstEnabled: boolean;
  magDistRejectionEnabled: boolean;
  biasSigmaInit: number;
  biasForgettingTime: number;
  biasClip: number;
  biasSigmaMotion: number;
  biasSigmaMotion6D: number;
  biasVerticalForgettingFactor: number;
  biasSigmaRest: number;
  restMinT: number;
  restFilterTau: number;
  restThGyr: number;
  restThAcc: number;
  magCurrentTau: number;
  magRefTau: number;
  magNormTh: number;
  magDipTh: number;
  magNewTime: number;
  magNewFirstTime: number;
  magNewMinGyr: number;
  magMinUndisturbedTime: number;
  magMaxRejectionTime: number;
  magRejectionFactor: number;
  magMuteFromStart: boolean;
  magFirstFieldWithoutRotation: boolean;
  magGradedTrust: boolean;
  magTrustFullBelow: number;
  magTrustMuteAbove: number;
  magTrustHeadingSigma: number;
  magTrustHeadingTau: number;
  magTrustRecoveryTime: number;
  magTrustUnverifiedGain: number;
  magTrustUnverifiedMuteAbove: number;
  magHoldTime: number;
  magHardIronTau: number;
  magHardIronRidge: number;
  magHardIronMaxResidual: number;
  magHardIronMaxResidualRatio: number;
  magHardIronMinTime: number;
  magHardIronChangeTime: number;
  magHardIronMinSpread: number;
  magHardIronMinSpreadKnown: number;
  magHardIronKeepSameFieldHeading: boolean;
  gyroScaleEstEnabled: boolean;
  gyroScaleSigmaInit: number;
  gyroScaleForgettingTime: number;
  gyroScaleRateNoise: number;
  gyroScaleMinRate: number;
  gyroScaleMaxAccDev: number;
  gyroScaleClip: number;
}

const num = numberParam;
const bool = booleanParam;
const GS = DEFAULT_GYRO_SCALE_PARAMS;

/**
 * The definition of {@link VqfParams}. Ranges are what the filter keeps stable on real recordings
 * (test/fusion/param-ranges.test.ts walks each end). `magTrustFullBelow` ≤ 1 < `magTrustMuteAbove`
 * keeps the graded ramp between them non-empty.
 */
export const VQF_PARAMS_SPEC = defineParams<VqfParams>({
  tauAcc: num(3, 0.1, 30, 's', 'Tilt time constant', 'low-pass of the accelerometer in the almost-inertial frame: longer averages out more acceleration'),
  tauMag: num(9, 0.1, 60, 's', 'Heading time constant', 'how slowly the magnetometer corrects heading'),
  motionBiasEstEnabled: bool(true, 'Bias estimate in motion', 'learn the gyro bias while moving'),
  restBiasEstEnabled: bool(true, 'Bias estimate at rest', 'learn the gyro bias while the sensor is still'),
  magDistRejectionEnabled: bool(true, 'Reject magnetic disturbances', 'mute heading correction while the field differs from the learnt one'),
  biasSigmaInit: num(0.5, 0.01, 5, '°/s', 'Initial bias uncertainty', 'how far the gyro bias may be from 0 at start'),
  biasForgettingTime: num(100, 1, 1000, 's', 'Bias forgetting time', 'time for the bias uncertainty to grow by 0.1 °/s without updates'),
  biasClip: num(2, 0.1, 10, '°/s', 'Largest bias', 'the bias estimate is clipped to this per axis'),
  biasSigmaMotion: num(0.06, 0.005, 1, '°/s', 'Bias uncertainty in motion (9D)', "steady bias uncertainty while moving with a magnetometer (the paper's 0.1 lets accelerations move the bias more)"),
  biasSigmaMotion6D: num(0.1, 0.005, 1, '°/s', 'Bias uncertainty in motion (6D)', "the same before any magnetometer sample (the paper's value)"),
  biasVerticalForgettingFactor: num(1e-4, 0, 1, '', 'Vertical bias weight', 'relative weight of the vertical bias component in motion (it is not observable from tilt)'),
  biasSigmaRest: num(0.03, 0.005, 1, '°/s', 'Bias uncertainty at rest', 'steady bias uncertainty while still'),
  restMinT: num(1.5, 0, 10, 's', 'Rest time', 'how long gyro and accelerometer must be quiet before the sensor counts as at rest'),
  restFilterTau: num(0.5, 0, 5, 's', 'Rest low-pass', 'time constant of the low-pass the rest thresholds compare against'),
  restThGyr: num(2, 0, 20, '°/s', 'Rest gyro threshold', 'largest gyro deviation that still counts as rest'),
  restThAcc: num(0.5, 0, 5, 'm/s²', 'Rest accelerometer threshold', 'largest accelerometer deviation that still counts as rest'),
  magCurrentTau: num(0.05, 0, 1, 's', 'Field low-pass', "time constant of the field's norm and dip before they are compared"),
  magRefTau: num(20, 0, 100, 's', 'Field reference time constant', 'how slowly the learnt field follows an undisturbed field'),
  magNormTh: num(0.1, 0.01, 1, '', 'Field norm tolerance', 'relative deviation of the field strength still taken as undisturbed (0.1 = ±10 %)'),
  magDipTh: num(10, 0.5, 90, '°', 'Field dip tolerance', 'deviation of the dip angle still taken as undisturbed'),
  magNewTime: num(20, 0, 100, 's', 'New field time', 'rotation time before a different steady field is accepted'),
  magNewFirstTime: num(5, 0, 60, 's', 'First field time', 'the same for the first field'),
  magNewMinGyr: num(20, 0, 200, '°/s', 'New field rotation rate', 'rotation faster than this counts towards accepting a field'),
  magMinUndisturbedTime: num(0.5, 0, 10, 's', 'Undisturbed time', 'time the field must match before it is trusted again'),
  magMaxRejectionTime: num(60, 0, 300, 's', 'Longest rejection', 'longest time a disturbed field is fully muted'),
  magRejectionFactor: num(2, 1, 10, '', 'Rejection factor', 'gain divisor after the longest rejection'),
  magMuteFromStart: bool(true, 'Mute from start', 'a field disturbed from the first sample is muted too (VQF: it corrects at reduced gain)'),
  magFirstFieldWithoutRotation: bool(true, 'First field at rest', 'accept the first field without rotation (VQF: only time rotating counts)'),
  magGradedTrust: bool(true, 'Graded magnetometer trust', "the heading gain falls continuously with the field's deviation (VQF: mute, half or full)"),
  magTrustFullBelow: num(0.5, 0, 1, '', 'Full trust below', 'graded: deviation, as a ratio of the tolerances, up to which the gain is full'),
  magTrustMuteAbove: num(2, 1.2, 10, '', 'Muted above', 'graded: deviation ratio from which the field is muted'),
  magTrustHeadingSigma: num(8, 0, 90, '°', 'Heading spread', 'graded: spread of the field heading that halves the gain; 0 does not use it'),
  magTrustHeadingTau: num(1, 0, 10, 's', 'Heading spread time constant', "graded: time constant of the field heading's mean and spread"),
  magTrustRecoveryTime: num(1, 0, 10, 's', 'Trust recovery time', 'graded: time for the gain to climb from 0 back to full'),
  magTrustUnverifiedGain: num(0.5, 0, 1, '', 'Unverified field gain', 'graded: gain factor while the learnt field is not yet verified by rotation (it may include a magnet on the sensor)'),
  magTrustUnverifiedMuteAbove: num(4, 0, 20, '', 'Unverified muted above', 'graded: deviation ratio from which an unverified field is muted all the same'),
  magHoldTime: num(0.05, 0, 1, 's', 'Magnetometer hold', 'how long a magnetometer sample keeps correcting the following IMU samples (the AK8963 runs at 100 Hz); 0 uses each once'),
  magHardIronTau: num(20, 0, 300, 's', 'Hard-iron window', 'online hard-iron fit: window of the fit of a constant sensor-frame offset (a magnet on the sensor) from rotation; 0 = off (VQF)'),
  magHardIronRidge: num(0.05, 0.001, 1, '', 'Hard-iron ridge', 'rotation spread (0…1) below which a direction of the offset keeps its previous value'),
  magHardIronMaxResidual: num(0.15, 0.01, 1, '', 'Hard-iron residual', 'largest RMS residual of an accepted fit, as a fraction of the field'),
  magHardIronMaxResidualRatio: num(0.5, 0.01, 1, '', 'Hard-iron evidence', 'largest ratio of the first fit\'s residual variance to that without an offset'),
  magHardIronMinTime: num(5, 0, 60, 's', 'Hard-iron least time', 'least fitted time before a fit is accepted'),
  magHardIronMinSpread: num(0, 0, 1, '', 'Hard-iron least spread', 'least rotation spread (0…1, smallest eigenvalue of the fit per reading) before the first offset is accepted'),
  magHardIronMinSpreadKnown: num(0.05, 0, 1, '', 'Hard-iron least spread, heading known', 'the same while the field reference is verified (the heading is known and the gyro holds it): an offset appearing later waits until rotation excites every direction of it (0.05: the ridge)'),
  magHardIronKeepSameFieldHeading: bool(false, 'Hard-iron: same field keeps heading', 'a new offset restarts the heading learnt from an unverified reference only when the fitted field differs from that reference beyond the norm or dip tolerance; otherwise only what the field moved the heading by while judged disturbed is undone. Off (the default) restarts it always (docs/fusion.md: better online, but the offline smoother then loses trial 33)'),
  magHardIronChangeTime: num(2, 0.1, 30, 's', 'Hard-iron change time', 'time the newest readings must contradict the fit before it starts again with no offset (a magnet removed)'),
  gyroScaleEstEnabled: bool(true, 'Gyro scale estimate', 'learn a per-axis gyro scale error online from the part of the accelerometer\'s inclination correction that follows the rate (runs with the in-motion bias estimate; off: VQF, docs/fusion.md)'),
  gyroScaleSigmaInit: num(GS.sigmaInit * 100, 0.01, 10, '%', 'Initial scale uncertainty', 'gyro scale: how far each axis\'s scale may be from 1 at start'),
  gyroScaleForgettingTime: num(GS.forgettingTime, 10, 1e5, 's', 'Scale forgetting time', 'gyro scale: time for the uncertainty to grow by 0.1 % without observations'),
  gyroScaleRateNoise: num((GS.rateNoise * 180) / Math.PI, 1, 100, '°/s·√s', 'Scale measurement noise', 'gyro scale: noise density of the drift rate read from the inclination correction at tauAcc 3 s, scaled by 3 s / tauAcc (larger: slower, less fit to accelerations)'),
  gyroScaleMinRate: num((GS.minRate * 180) / Math.PI, 0, 1000, '°/s', 'Scale least rate', 'gyro scale: observed only while rotating faster than this'),
  gyroScaleMaxAccDev: num(GS.maxAccDev, 0.01, 50, 'm/s²', 'Scale acceleration limit', 'gyro scale: observed only while the accelerometer low-passed in the almost-inertial frame is within this of g (accelerations that average out there pass)'),
  gyroScaleClip: num(GS.clip * 100, 0.1, 10, '%', 'Largest scale error', 'gyro scale: the estimate is clipped to this per axis (MPU-9250: ±3 %)'),
});

export const DEFAULT_VQF_PARAMS: Readonly<VqfParams> = defaultsOf(VQF_PARAMS_SPEC);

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
  magHardIronTau: 0,
  gyroScaleEstEnabled: false,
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
  /** Hard-iron estimate (absent in states from before it). */
  hardIron?: MagHardIronState;
  /** Hard iron removed from the field now, µT. */
  hardIronApplied?: number[];
  /** Last reading fed to the hard-iron fit, µT (null: none), and the time since, s. */
  hardIronLast?: (number | null)[];
  sinceHardIron?: number | null;
  /** Heading correction taken from fields judged disturbed against the current reference, rad (magHardIronKeepSameFieldHeading). */
  disturbedPull?: number;
  /** Gyro scale estimate (absent in states from before it). */
  gyroScale?: GyroScaleState;
}

const DEG = Math.PI / 180;
/** Longest period filter coefficients are derived for, s: longer gaps would make the discrete designs unstable. */
const MAX_COEFF_DT = 0.1;
/** Relative change of the period that triggers new coefficients. */
const DT_TOLERANCE = 0.01;
/** Shortest time between two readings fed to the hard-iron fit, s (a 50 Hz subsample of the field). */
const HARD_IRON_MIN_PERIOD = 0.019;

// Indices into VqfFilter.x: its scalars, doubles in one plain array (doubleZeros). As object fields their
// representation follows the values given (a Smi first, a double later; a second filter with other
// params), each change a new map that deoptimises the per-sample code, and the rarely run parts
// (the hard-iron path) then run unoptimised for thousands of samples, boxing every double. A field
// written rarely (the hard-iron fits seen) is taken for a constant until its next write deoptimises.
const DT = 0, MAG_DT = 1, SINCE_MAG = 2, K_MAG = 3, DELTA = 4, K_MAG_INIT = 5, DELTA_COS = 6, DELTA_SIN = 7;
const HELD_MAG_AGE = 8, SINCE_HARD_IRON = 9, MAG_HOLD_TIME = 10, TAU_MAG = 11, MAG_NORM_TH = 12, HARD_IRON_SEEN = 13, DISTURBED_PULL = 14, SLOTS = 15;

export class VqfFilter extends FilterBase<VqfParams> implements OrientationFilter {
  readonly usesMag = true;
  private readonly x = doubleZeros(SLOTS);
  private readonly gyrQuat: Quat = doubleArray(1, 0, 0, 0);
  private readonly accQuat: Quat = doubleArray(1, 0, 0, 0);
  /** The un-normalised product of an update, normalised into its quaternion by {@link setNormalized}. */
  private readonly qNew: Quat = doubleArray(1, 0, 0, 0);
  private readonly accLpFilter: ButterworthLowpass;
  private readonly restDetector: RestDetector;
  private readonly biasEstimator: GyroBiasEstimator;
  private readonly magDetector: MagDisturbanceDetector;
  private readonly hardIron: MagHardIronEstimator;
  private readonly scaleEstimator: GyroScaleEstimator;
  /** Hard iron removed from the field now, µT (sensor frame). */
  private readonly hardIronApplied: Vec3 = doubleArray(0, 0, 0);
  private readonly magCorr: Vec3 = doubleArray(0, 0, 0);
  private readonly lastRawMag: Vec3 = [NaN, NaN, NaN];
  // scratch
  private readonly rate: Vec3 = doubleArray(0, 0, 0);
  private readonly v: Vec3 = doubleArray(0, 0, 0);
  private readonly accEarth: Vec3 = doubleArray(0, 0, 0);
  private readonly heldMag: Vec3 = doubleArray(0, 0, 0);
  /** q_acc ⊗ q_gyr, kept current ({@link updateQuat6D}): read by the bias update, the hard-iron fit and the outputs. */
  private readonly q6: Quat = doubleArray(1, 0, 0, 0);
  private magSeen = false;
  // Derived from the params (deriveFlags), so the per-sample path reads fields, not the params object.
  private biasOn = true;
  private hardIronOn = true;
  private rejectOn = true;
  private keepSameFieldHeading = false;
  private scaleOn = false;

  constructor(params?: Partial<VqfParams>) {
    super('vqf', VQF_PARAMS_SPEC, params);
    this.initScalars();
    const dt0 = 0.01;
    this.accLpFilter = new ButterworthLowpass(3, this.params.tauAcc, dt0);
    this.restDetector = new RestDetector(this.restConfig(), dt0);
    this.biasEstimator = new GyroBiasEstimator(this.biasConfig(), dt0);
    this.magDetector = new MagDisturbanceDetector(this.magConfig(), dt0);
    this.hardIron = new MagHardIronEstimator(this.hardIronConfig());
    this.scaleEstimator = new GyroScaleEstimator(this.scaleParams(), dt0);
    this.deriveFlags();
  }

  /** The params' switches and constants the per-sample path needs, as fields. */
  private deriveFlags(): void {
    const p = this.params;
    this.biasOn = p.motionBiasEstEnabled || p.restBiasEstEnabled;
    this.hardIronOn = p.magHardIronTau > 0;
    this.rejectOn = p.magDistRejectionEnabled;
    this.keepSameFieldHeading = p.magHardIronKeepSameFieldHeading;
    this.scaleOn = p.gyroScaleEstEnabled;
    this.x[MAG_HOLD_TIME] = p.magHoldTime;
    this.x[TAU_MAG] = p.tauMag;
    this.x[MAG_NORM_TH] = p.magNormTh;
  }

  /** The scalars' start values (see {@link reset}). */
  private initScalars(): void {
    const x = this.x;
    x[DT] = 0;
    x[MAG_DT] = 0;
    x[SINCE_MAG] = 0;
    x[K_MAG] = 0;
    x[DELTA] = 0;
    x[K_MAG_INIT] = 1;
    x[DELTA_COS] = 1;
    x[DELTA_SIN] = 0;
    x[HELD_MAG_AGE] = Number.MAX_VALUE;
    x[SINCE_HARD_IRON] = Infinity;
    x[DISTURBED_PULL] = 0;
  }

  /** Processes one sample; see {@link OrientationFilter.update}. A non-positive or non-finite `dt` skips it. */
  update(gyr: Readonly<Vec3>, acc: Readonly<Vec3>, mag: Readonly<Vec3> | null, dt: number): void {
    if (!(dt > 0) || dt === Infinity) return;
    const cdt = dt < MAX_COEFF_DT ? dt : MAX_COEFF_DT;
    if (!(Math.abs(cdt - this.x[DT]) <= DT_TOLERANCE * this.x[DT])) this.setup(cdt);
    this.x[SINCE_MAG] += dt;
    this.x[SINCE_HARD_IRON] += dt;
    if (Number.isFinite(gyr[0]) && Number.isFinite(gyr[1]) && Number.isFinite(gyr[2])) this.updateGyr(gyr, dt);
    const an = acc[0] * acc[0] + acc[1] * acc[1] + acc[2] * acc[2];
    // q6 once per sample (updateAcc's bias update, the hard-iron fit and the outputs read it).
    // `=== true`: a boolean result read without a strict comparison compiles to a generic ToBoolean.
    if (!(an > 0 && Number.isFinite(an) && this.updateAcc(acc, cdt) === true)) this.updateQuat6D();
    this.x[HELD_MAG_AGE] += dt;
    if (mag !== null) {
      const mn = mag[0] * mag[0] + mag[1] * mag[1] + mag[2] * mag[2];
      if (mn > 0 && Number.isFinite(mn)) {
        if (this.magSeen === false) {
          this.magSeen = true;
          this.biasEstimator.configure(this.biasConfig(), this.x[DT]);
        }
        let field: Readonly<Vec3> = mag;
        if (this.hardIronOn === true) field = this.removeHardIron(mag);
        rotate(this.gyrQuat, field, this.heldMag);
        this.x[HELD_MAG_AGE] = 0;
        this.updateMag(this.heldMag);
        return;
      }
    }
    if (this.x[HELD_MAG_AGE] > 0 && this.x[HELD_MAG_AGE] <= this.x[MAG_HOLD_TIME]) this.updateMag(this.heldMag);
  }

  /**
   * Feeds the hard-iron fit with `mag` µT (sensor frame) and returns the field with the accepted
   * offset removed. Small, so V8 inlines it into update: the fit itself runs for one reading in six
   * ({@link feedHardIron}).
   */
  private removeHardIron(mag: Readonly<Vec3>): Readonly<Vec3> {
    // A repeated reading (a held magnetometer row) is one measurement, not one per IMU sample; and
    // the fit spans 20 s, so readings closer than HARD_IRON_MIN_PERIOD add nothing but cost.
    const lr = this.lastRawMag;
    if (this.x[SINCE_HARD_IRON] >= HARD_IRON_MIN_PERIOD && (mag[0] !== lr[0] || mag[1] !== lr[1] || mag[2] !== lr[2])) this.feedHardIron(mag);
    const ap = this.hardIronApplied;
    const c = this.magCorr;
    c[0] = mag[0] - ap[0];
    c[1] = mag[1] - ap[1];
    c[2] = mag[2] - ap[2];
    return c;
  }

  /** One reading `mag` µT into the hard-iron fit; takes up a changed offset (only the fit changes it). */
  private feedHardIron(mag: Readonly<Vec3>): void {
    const lr = this.lastRawMag;
    lr[0] = mag[0];
    lr[1] = mag[1];
    lr[2] = mag[2];
    const q6 = this.q6;
    const hi = this.hardIron;
    const inp = hi.input;
    inp[0] = this.x[SINCE_HARD_IRON];
    inp[1] = q6[0];
    inp[2] = q6[1];
    inp[3] = q6[2];
    inp[4] = q6[3];
    inp[5] = mag[0];
    inp[6] = mag[1];
    inp[7] = mag[2];
    hi.headingKnown = this.magDetector.verified;
    hi.update();
    this.x[SINCE_HARD_IRON] = 0;
    if (hi.acceptCount !== this.x[HARD_IRON_SEEN]) this.takeHardIron();
  }

  /**
   * Applies the fit's new offset. One that moved by more than the norm tolerance makes the old
   * disturbance reference meaningless: it becomes the fitted field (and the heading start-up runs
   * again if the old reference had never been verified by rotation).
   */
  private takeHardIron(): void {
    const hi = this.hardIron;
    const ap = this.hardIronApplied;
    this.x[HARD_IRON_SEEN] = hi.acceptCount;
    const o = hi.offset, h = hi.field;
    const dx = o[0] - ap[0], dy = o[1] - ap[1], dz = o[2] - ap[2];
    const hn = Math.sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
    ap[0] = o[0];
    ap[1] = o[1];
    ap[2] = o[2];
    // A restarted fit (no offset now) keeps the reference: it was the corrected field, which is
    // what the raw field is again once the magnet is gone.
    const th = this.x[MAG_NORM_TH];
    if (hi.hasAccepted && dx * dx + dy * dy + dz * dz > th * th * hn * hn) {
      const sinDip = h[2] / hn;
      const dip = -Math.asin(sinDip > 1 ? 1 : sinDip < -1 ? -1 : sinDip);
      // Heading learnt from an unverified reference came from the uncorrected field: learn it anew.
      // With keepSameFieldHeading, not if the fitted field is that reference's field (by the
      // detector's tolerances): the heading learnt from it stands, and only what the field moved it
      // by while judged disturbed (the magnet's doing, now explained by the offset) is undone.
      if (!this.magDetector.verified) {
        if (this.keepSameFieldHeading === true && this.magDetector.matchesReference(hn, dip)) {
          let d = this.x[DELTA] - this.x[DISTURBED_PULL];
          d = Math.atan2(Math.sin(d), Math.cos(d));
          this.x[DELTA] = d;
          this.x[DELTA_COS] = Math.cos(0.5 * d);
          this.x[DELTA_SIN] = Math.sin(0.5 * d);
        } else {
          this.x[K_MAG_INIT] = 1;
        }
      }
      this.x[DISTURBED_PULL] = 0;
      this.magDetector.setReference(hn, dip);
    }
  }

  /** Derives all coefficients for sample period `dt` s (params and mag period kept). */
  private setup(dt: number): void {
    this.x[DT] = dt;
    const p = this.params;
    this.accLpFilter.configure(p.tauAcc, dt);
    this.restDetector.configure(this.restConfig(), dt);
    this.hardIron.configure(this.hardIronConfig());
    this.biasEstimator.configure(this.biasConfig(), dt);
    this.scaleEstimator.configure(this.scaleParams(), dt);
    if (this.x[MAG_DT] > 0) this.setupMag(this.x[MAG_DT]);
  }

  /** Derives the mag coefficients for mag period `magDt` s. */
  private setupMag(magDt: number): void {
    this.x[MAG_DT] = magDt;
    this.x[K_MAG] = gainFromTau(this.params.tauMag, magDt);
    this.magDetector.configure(this.magConfig(), magDt);
  }

  private updateGyr(gyr: Readonly<Vec3>, dt: number): void {
    this.restDetector.updateGyr(gyr);
    const b = this.biasEstimator.bias;
    let gx = gyr[0] - b[0], gy = gyr[1] - b[1], gz = gyr[2] - b[2];
    if (this.scaleOn === true) {
      const g = this.scaleEstimator.gain;
      gx *= g[0];
      gy *= g[1];
      gz *= g[2];
    }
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
    const p = this.qNew;
    p[0] = q[0] * c - q[1] * dx - q[2] * dy - q[3] * dz;
    p[1] = q[0] * dx + q[1] * c + q[2] * dz - q[3] * dy;
    p[2] = q[0] * dy - q[1] * dz + q[2] * c + q[3] * dx;
    p[3] = q[0] * dz + q[1] * dy - q[2] * dx + q[3] * c;
    setNormalized(q, p);
  }

  /** Inclination correction, then {@link q6} and the bias update; false if the low-passed acc was zero (neither ran). */
  private updateAcc(acc: Readonly<Vec3>, dt: number): boolean {
    this.restDetector.updateAcc(acc, dt);
    // Low-pass in the almost-inertial frame I, then bring into the 6D earth frame.
    rotate(this.gyrQuat, acc, this.v);
    this.accLpFilter.step3(this.v, this.v);
    const ae = this.accEarth;
    rotate(this.accQuat, this.v, ae);
    const n = Math.sqrt(ae[0] * ae[0] + ae[1] * ae[1] + ae[2] * ae[2]);
    if (!(n > 0)) return false;
    const inv = 1 / n;
    ae[0] *= inv;
    ae[1] *= inv;
    ae[2] *= inv;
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
    const p = this.qNew;
    p[0] = cw * q[0] - cx * q[1] - cy * q[2];
    p[1] = cw * q[1] + cx * q[0] + cy * q[3];
    p[2] = cw * q[2] - cx * q[3] + cy * q[0];
    p[3] = cw * q[3] + cx * q[2] - cy * q[1];
    setNormalized(q, p);
    this.updateQuat6D();
    if (this.biasOn === true) this.biasEstimator.update(this.q6, ae, this.restDetector.rest, this.restDetector.gyrLp);
    if (this.scaleOn === true) {
      // GyroScaleEstimator.accumulate written out (a call per sample cost more than its stores); its update once per block.
      const se = this.scaleEstimator;
      const inp = se.input, r = this.rate;
      inp[IN_TIME] += dt;
      inp[IN_COUNT] += 1;
      inp[IN_SX] += r[0];
      inp[IN_SY] += r[1];
      inp[IN_SZ] += r[2];
      inp[IN_ACC_NORM] = n;
      if (inp[IN_COUNT] >= inp[IN_BLOCK]) se.update(this.q6, this.biasEstimator.residual, this.biasEstimator.inMotion);
    }
    return true;
  }

  /** Heading correction from a field `magI` µT given in the almost-inertial frame. */
  private updateMag(magI: Readonly<Vec3>): void {
    const magDt = this.x[SINCE_MAG] < MAX_COEFF_DT ? this.x[SINCE_MAG] : MAX_COEFF_DT;
    this.x[SINCE_MAG] = 0;
    if (!(Math.abs(magDt - this.x[MAG_DT]) <= DT_TOLERANCE * this.x[MAG_DT])) this.setupMag(magDt);
    const me = this.v;
    rotate(this.accQuat, magI, me);
    let k = this.x[K_MAG];
    let heading: number;
    if (this.rejectOn === true) {
      this.magDetector.update(me, this.restDetector.gyrLp);
      k *= this.magDetector.gain;
      heading = this.magDetector.heading;
    } else {
      heading = Math.atan2(me[0], me[1]);
    }
    if (me[0] === 0 && me[1] === 0) return; // field straight up or down: no heading information
    // Angles wrapped to (−π, π] by one 2π step (both sums are within (−2π, 2π]), written out: a
    // wrapAngle call V8 does not inline here boxes its argument and result, two allocations per sample.
    let dis = heading - this.x[DELTA];
    if (dis > Math.PI) dis -= 2 * Math.PI;
    else if (dis <= -Math.PI) dis += 2 * Math.PI;
    // Fast start: the N-th mag sample gets at least gain 1/N (a running mean) until τ_mag is reached.
    // Branches that pick values, not accesses: the end of the start-up comes once, late, and an
    // access first run then would lack type feedback and deoptimise this function.
    const kInit = this.x[K_MAG_INIT];
    if (kInit !== 0) {
      k = k < kInit ? kInit : k;
      const next = kInit / (kInit + 1);
      this.x[K_MAG_INIT] = next * this.x[TAU_MAG] < this.x[MAG_DT] ? 0 : next;
    }
    // What a field judged disturbed moves δ by, kept to be undone if a fit shows it was the reference's field plus a magnet.
    if (this.keepSameFieldHeading === true && this.magDetector.disturbed === true && this.magDetector.hasReference === true) this.x[DISTURBED_PULL] += k * dis;
    let delta = this.x[DELTA] + k * dis;
    if (delta > Math.PI) delta -= 2 * Math.PI;
    else if (delta <= -Math.PI) delta += 2 * Math.PI;
    // A muted field leaves δ as it was: its cos and sin too (two trig calls per sample while muted).
    if (delta !== this.x[DELTA]) {
      this.x[DELTA_COS] = Math.cos(0.5 * delta);
      this.x[DELTA_SIN] = Math.sin(0.5 * delta);
    }
    this.x[DELTA] = delta;
  }

  /** {@link q6} = q_acc ⊗ q_gyr (after each update, reset and setState). */
  private updateQuat6D(): void {
    multiply(this.accQuat, this.gyrQuat, this.q6);
  }

  // The outputs are products of unit quaternions (each normalised in its update): unit to rounding, not normalised again.
  getQuat(out: Quat = [1, 0, 0, 0]): Quat {
    const q = this.q6;
    const c = this.x[DELTA_COS];
    const s = this.x[DELTA_SIN];
    const w = c * q[0] - s * q[3];
    const x = c * q[1] - s * q[2];
    const y = c * q[2] + s * q[1];
    const z = c * q[3] + s * q[0];
    out[0] = w;
    out[1] = x;
    out[2] = y;
    out[3] = z;
    return out;
  }

  /** The estimate without magnetometer heading (δ = 0), `[w, x, y, z]`. */
  getQuat6D(out: Quat = [1, 0, 0, 0]): Quat {
    const q = this.q6;
    out[0] = q[0];
    out[1] = q[1];
    out[2] = q[2];
    out[3] = q[3];
    return out;
  }

  getRate(out: Vec3 = [0, 0, 0]): Vec3 {
    out[0] = this.rate[0];
    out[1] = this.rate[1];
    out[2] = this.rate[2];
    return out;
  }

  override getFlags(): FilterFlags {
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

  /** Whether the field reference has matched the field during rotation (or was accepted after rotation): the heading is known. */
  get magReferenceVerified(): boolean {
    return this.magDetector.verified;
  }

  /**
   * Whether the heading is being corrected from a field the detector judges disturbed (after
   * `magMaxRejectionTime` of muting, or at a graded gain above 0): the heading then follows that field.
   */
  get magCorrectingFromDisturbed(): boolean {
    return this.magDetector.disturbed && this.magDetector.gain > 0;
  }

  /** The field reference the disturbance detector judges by: norm µT (0 while none) into `out[0]`, dip rad into `out[1]`. */
  getMagReference(out: [number, number] = [0, 0]): [number, number] {
    const r = this.magDetector.reference;
    out[0] = r.norm;
    out[1] = r.dip;
    return out;
  }

  /** The gyro scale error estimate per axis (fraction: the gyro reads 1 + s times the rate; 0 while `gyroScaleEstEnabled` is off). */
  getGyroScale(out: Vec3 = [0, 0, 0]): Vec3 {
    const s = this.scaleEstimator.scale;
    out[0] = s[0];
    out[1] = s[1];
    out[2] = s[2];
    return out;
  }

  /** The hard-iron offset removed from the field now, µT, sensor frame (0 while none is accepted). */
  getHardIronOffset(out: Vec3 = [0, 0, 0]): Vec3 {
    out[0] = this.hardIronApplied[0];
    out[1] = this.hardIronApplied[1];
    out[2] = this.hardIronApplied[2];
    return out;
  }

  reset(): void {
    this.initScalars();
    this.gyrQuat.fill(0);
    this.gyrQuat[0] = 1;
    this.accQuat.fill(0);
    this.accQuat[0] = 1;
    this.updateQuat6D();
    this.rate.fill(0);
    this.heldMag.fill(0);
    this.magSeen = false;
    this.biasEstimator.configure(this.biasConfig(), this.x[DT] > 0 ? this.x[DT] : 0.01);
    this.accLpFilter.reset();
    this.restDetector.reset();
    this.biasEstimator.reset();
    this.magDetector.reset();
    this.hardIron.reset();
    this.scaleEstimator.reset();
    this.hardIronApplied.fill(0);
    this.x[HARD_IRON_SEEN] = 0;
    this.lastRawMag.fill(NaN);
  }

  getState(): VqfState {
    return {
      dt: this.x[DT],
      magDt: this.x[MAG_DT],
      sinceMag: this.x[SINCE_MAG],
      gyrQuat: [...this.gyrQuat],
      accQuat: [...this.accQuat],
      rate: [...this.rate],
      delta: this.x[DELTA],
      kMagInit: this.x[K_MAG_INIT],
      heldMag: [...this.heldMag],
      heldMagAge: this.x[HELD_MAG_AGE],
      magSeen: this.magSeen,
      accLp: this.accLpFilter.getState(),
      rest: this.restDetector.getState(),
      bias: this.biasEstimator.getState(),
      mag: this.magDetector.getState(),
      hardIron: this.hardIron.getState(),
      hardIronApplied: [...this.hardIronApplied],
      hardIronLast: this.lastRawMag.map((v) => (Number.isNaN(v) ? null : v)),
      sinceHardIron: Number.isFinite(this.x[SINCE_HARD_IRON]) ? this.x[SINCE_HARD_IRON] : null,
      disturbedPull: this.x[DISTURBED_PULL],
      gyroScale: this.scaleEstimator.getState(),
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
    if (s.hardIron) this.hardIron.setState(s.hardIron);
    else this.hardIron.reset();
    if (s.gyroScale) this.scaleEstimator.setState(s.gyroScale);
    else this.scaleEstimator.reset();
    this.x[HARD_IRON_SEEN] = this.hardIron.acceptCount;
    for (let i = 0; i < 3; i++) {
      this.hardIronApplied[i] = Number(s.hardIronApplied?.[i] ?? 0);
      const v = s.hardIronLast?.[i];
      this.lastRawMag[i] = typeof v === 'number' ? v : NaN;
    }
    this.x[SINCE_HARD_IRON] = Number.isFinite(s.sinceHardIron) ? (s.sinceHardIron as number) : Infinity;
    this.x[DISTURBED_PULL] = Number.isFinite(s.disturbedPull) ? (s.disturbedPull as number) : 0;
    for (let i = 0; i < 4; i++) {
      this.gyrQuat[i] = s.gyrQuat[i];
      this.accQuat[i] = s.accQuat[i];
    }
    this.updateQuat6D();
    this.x[DELTA] = s.delta as number;
    this.x[DELTA_COS] = Math.cos(0.5 * this.x[DELTA]);
    this.x[DELTA_SIN] = Math.sin(0.5 * this.x[DELTA]);
    this.x[K_MAG_INIT] = Number(s.kMagInit);
    this.x[SINCE_MAG] = Number(s.sinceMag);
    for (let i = 0; i < 3; i++) this.heldMag[i] = Number(s.heldMag?.[i] ?? 0);
    this.x[HELD_MAG_AGE] = Number.isFinite(s.heldMagAge) ? (s.heldMagAge as number) : Number.MAX_VALUE;
    this.magSeen = s.magSeen === true;
    for (let i = 0; i < 3; i++) this.rate[i] = Number(s.rate?.[i] ?? 0);
    this.x[MAG_DT] = s.magDt as number;
    if ((s.dt as number) > 0) this.setup(s.dt as number);
    else this.x[DT] = 0;
  }

  protected override paramsChanged(): void {
    this.deriveFlags();
    if (this.x[DT] > 0) this.setup(this.x[DT]);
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

  private scaleParams(): GyroScaleParams {
    const p = this.params;
    return {
      ...DEFAULT_GYRO_SCALE_PARAMS,
      tauAcc: p.tauAcc,
      sigmaInit: p.gyroScaleSigmaInit / 100,
      forgettingTime: p.gyroScaleForgettingTime,
      rateNoise: p.gyroScaleRateNoise * DEG,
      minRate: p.gyroScaleMinRate * DEG,
      maxAccDev: p.gyroScaleMaxAccDev,
      clip: p.gyroScaleClip / 100,
    };
  }

  private hardIronConfig(): MagHardIronConfig {
    const p = this.params;
    return { tau: p.magHardIronTau, ridge: p.magHardIronRidge, maxResidual: p.magHardIronMaxResidual, maxResidualRatio: p.magHardIronMaxResidualRatio, minTime: p.magHardIronMinTime, changeTime: p.magHardIronChangeTime, minSpread: p.magHardIronMinSpread, minSpreadKnown: p.magHardIronMinSpreadKnown };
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

// setNormalized, rotate and multiply stay local on purpose: with math/quat.ts's quatRotate (and a module
// quatSetNormalized) VqfFilter ran at 0.72× the updates/s on BROAD trial 07 (median of 15
// interleaved runs); quatMultiply, shared by every filter and too large for V8 to inline here, cost a
// call per sample (callgrind: 114 instructions per update). setNormalized also differs from quatNormalize: it scales by the inverse norm and
// keeps the last good value on a degenerate input, where quatNormalize returns the identity.

/**
 * Sets `q` to `p` normalised; keeps `q` if `p` is zero or non-finite. `p` is an array, not four
 * numbers: when V8 happens not to inline this call (about one fresh process in seven) each number
 * argument is boxed, 64 B per update.
 */
function setNormalized(q: Quat, p: Readonly<Quat>): void {
  const w = p[0], x = p[1], y = p[2], z = p[3];
  const n = Math.sqrt(w * w + x * x + y * y + z * z);
  if (!(n > 1e-300 && n < Infinity)) return;
  const inv = 1 / n;
  q[0] = w * inv;
  q[1] = x * inv;
  q[2] = y * inv;
  q[3] = z * inv;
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

/** `a ⊗ b` into `out` (may alias neither): math/quat.ts's quatMultiply, the same products in the same order. */
function multiply(a: Readonly<Quat>, b: Readonly<Quat>, out: Quat): void {
  const aw = a[0], ax = a[1], ay = a[2], az = a[3];
  const bw = b[0], bx = b[1], by = b[2], bz = b[3];
  out[0] = aw * bw - ax * bx - ay * by - az * bz;
  out[1] = aw * bx + ax * bw + ay * bz - az * by;
  out[2] = aw * by - ax * bz + ay * bw + az * bx;
  out[3] = aw * bz + ax * by - ay * bx + az * bw;
}
