/**
 * Magnetic disturbance detection and rejection as in VQF: the field's norm and dip angle (in the
 * 6D earth frame) are compared with a slowly learnt reference; a mismatch marks the field
 * disturbed and mutes heading correction for up to `maxRejectionTime`, after which it is only
 * weakened. A different but steady field seen during enough rotation is accepted as the new reference.
 */
import type { Vec3 } from '../math/vec3.js';
import { ButterworthLowpass, type ButterworthLowpassState } from './butterworth-lowpass.js';
import { ImuError } from '../errors.js';
import { gainFromTau } from './first-order-gain.js';
import { doubleZeros } from './double-elements.js';

/** Settings in SI units (angles rad). */
export interface MagDisturbanceConfig {
  /** Time constant of the current norm/dip low-pass, s. */
  currentTau: number;
  /** Time constant with which the reference follows an undisturbed field, s. */
  refTau: number;
  /** Relative norm tolerance (0.1 = ±10 %). */
  normTh: number;
  /** Dip tolerance, rad. */
  dipTh: number;
  /** Rotation time a steady new field needs before it is accepted, s. */
  newTime: number;
  /** Same for the very first field, s. */
  newFirstTime: number;
  /** Rate (low-passed gyro norm) above which time counts towards acceptance, rad/s. */
  newMinGyr: number;
  /** Time the field must match the reference before it is trusted again, s. */
  minUndisturbedTime: number;
  /** Longest time heading correction is fully muted, s. */
  maxRejectionTime: number;
  /** Gain divisor after `maxRejectionTime`, and rate at which rejection time is paid back. */
  rejectionFactor: number;
  /**
   * Deviation from VQF: the rejection timer starts at 0, so a field disturbed from the first
   * sample is muted for up to `maxRejectionTime`. VQF starts it at `maxRejectionTime`: such a
   * field corrects heading at once, at 1/`rejectionFactor` of the gain.
   */
  muteFromStart: boolean;
  /**
   * Deviation from VQF: while no reference exists, time towards accepting the first field
   * counts without rotation. VQF counts it only while rotating faster than `newMinGyr`.
   */
  firstFieldWithoutRotation: boolean;
  /** Graded trust (docs/fusion.md) instead of VQF's mute/half/full gain. */
  graded: boolean;
  /** Graded: deviation ratio (of the norm/dip tolerances) up to which the field gets full gain. */
  trustFullBelow: number;
  /** Graded: deviation ratio from which the field is muted. */
  trustMuteAbove: number;
  /** Graded: spread of the field heading (about its mean over `trustHeadingTau`) that halves the gain, rad (0 = not used). */
  trustHeadingSigma: number;
  /** Graded: time constant of that heading mean and spread, s. */
  trustHeadingTau: number;
  /** Graded: time for the gain to climb from 0 back to full once the evidence allows, s. */
  trustRecoveryTime: number;
  /** Graded: gain factor while the reference is unverified (learnt without rotation), for deviations below `unverifiedMuteAbove`. */
  unverifiedGain: number;
  /** Graded: deviation ratio from which an unverified reference's field is muted. */
  unverifiedMuteAbove: number;
}

/** JSON state of a {@link MagDisturbanceDetector}. */
export interface MagDisturbanceState {
  disturbed: boolean;
  refNorm: number;
  refDip: number;
  undisturbedT: number;
  rejectT: number;
  candidateNorm: number;
  candidateDip: number;
  candidateT: number;
  /** Graded gain factor now (0…1). */
  trust: number;
  /** Mean field heading in the 6D frame, rad. */
  headMean: number;
  /** Spread (variance) of the field heading about that mean, rad² (−1 = no sample yet). */
  headVar: number;
  /** Time the field matched the reference while rotating, s (verifies a reference learnt at rest). */
  verifyT: number;
  filter: ButterworthLowpassState;
}

// Indices into MagDisturbanceDetector.x: the state and the settings, doubles in one plain array (doubleZeros).
// As object fields, a number's representation follows the values given (a Smi 0 first, a double
// later, a copied settings object per configure): each change gives the object a new map, which
// deoptimises the per-sample code; the rarely called parts then run unoptimised for thousands of
// samples, and unoptimised code boxes every double it computes (an allocation).
const REF_NORM = 0, REF_DIP = 1, UNDISTURBED_T = 2, REJECT_T = 3, CAND_NORM = 4, CAND_DIP = 5, CAND_T = 6;
const TRUST = 7, HEAD_MEAN = 8, HEAD_VAR = 9, VERIFY_T = 10, HEADING = 11, NORM = 12, DIP = 13, DT = 14, K_REF = 15, K_HEAD = 16;
const NORM_TH = 17, DIP_TH = 18, NEW_TIME = 19, NEW_FIRST_TIME = 20, NEW_MIN_GYR = 21, MIN_UNDISTURBED_T = 22;
const MAX_REJECTION_T = 23, REJECTION_FACTOR = 24, FULL_BELOW = 25, MUTE_ABOVE = 26, HEADING_SIGMA = 27, RECOVERY_T = 28;
const UNVERIFIED_GAIN = 29, UNVERIFIED_MUTE_ABOVE = 30;
// Derived in configure, not per sample (each the same operation on the same settings).
const REJECTION_GAIN = 31, MUTE_SPAN = 32, HEADING_SIGMA2 = 33, RECOVERY_STEP = 34, SLOTS = 35;
const PI = Math.PI, TWO_PI = 2 * Math.PI;

export class MagDisturbanceDetector {
  private readonly filter: ButterworthLowpass;
  // norm and dip, the input and output of the low-pass (a plain array like its other inputs)
  private readonly normDip: number[] = [0.5, 0.5];
  private readonly x = doubleZeros(SLOTS);
  private muteFromStart = true;
  private firstFieldWithoutRotation = true;
  private graded = true;
  /** Whether the field is judged disturbed now. */
  disturbed = true;

  /** `dt`: mag sample period, s. */
  constructor(cfg: MagDisturbanceConfig, dt: number) {
    this.filter = new ButterworthLowpass(2, cfg.currentTau, dt);
    this.configure(cfg, dt);
    this.reset();
  }

  /** New settings and/or mag sample period `dt` s. */
  configure(cfg: MagDisturbanceConfig, dt: number): void {
    const x = this.x;
    x[DT] = dt;
    this.filter.configure(cfg.currentTau, dt);
    x[K_REF] = gainFromTau(cfg.refTau, dt);
    x[K_HEAD] = gainFromTau(cfg.trustHeadingTau, dt);
    x[NORM_TH] = cfg.normTh;
    x[DIP_TH] = cfg.dipTh;
    x[NEW_TIME] = cfg.newTime;
    x[NEW_FIRST_TIME] = cfg.newFirstTime;
    x[NEW_MIN_GYR] = cfg.newMinGyr;
    x[MIN_UNDISTURBED_T] = cfg.minUndisturbedTime;
    x[MAX_REJECTION_T] = cfg.maxRejectionTime;
    x[REJECTION_FACTOR] = cfg.rejectionFactor;
    x[FULL_BELOW] = cfg.trustFullBelow;
    x[MUTE_ABOVE] = cfg.trustMuteAbove;
    x[HEADING_SIGMA] = cfg.trustHeadingSigma;
    x[RECOVERY_T] = cfg.trustRecoveryTime;
    x[UNVERIFIED_GAIN] = cfg.unverifiedGain;
    x[UNVERIFIED_MUTE_ABOVE] = cfg.unverifiedMuteAbove;
    x[REJECTION_GAIN] = 1 / x[REJECTION_FACTOR];
    x[MUTE_SPAN] = x[MUTE_ABOVE] - x[FULL_BELOW];
    x[HEADING_SIGMA2] = x[HEADING_SIGMA] * x[HEADING_SIGMA];
    x[RECOVERY_STEP] = x[RECOVERY_T] > 0 ? x[DT] / x[RECOVERY_T] : Infinity;
    this.muteFromStart = cfg.muteFromStart === true;
    this.firstFieldWithoutRotation = cfg.firstFieldWithoutRotation === true;
    this.graded = cfg.graded === true;
  }

  /** The current heading gain factor of graded trust (0…1). */
  get gain(): number {
    return this.x[TRUST];
  }

  /** Heading of the last field in the 6D earth frame, atan2(x, y), rad. */
  get heading(): number {
    return this.x[HEADING];
  }

  /** Whether a reference exists and has matched the field during rotation (or was accepted after rotation). */
  get verified(): boolean {
    // Both comparisons always run (see update): the second's first run would come late otherwise.
    const hasRef = this.x[REF_NORM] > 0;
    const long = this.x[VERIFY_T] >= this.x[NEW_FIRST_TIME];
    return hasRef && long;
  }

  /** Whether a reference has been learnt. */
  get hasReference(): boolean {
    return this.x[REF_NORM] > 0;
  }

  /** Whether a field of norm `norm` µT and dip `dip` rad matches the reference within the norm and dip tolerances (false without a reference). */
  matchesReference(norm: number, dip: number): boolean {
    const x = this.x;
    const refNorm = x[REF_NORM];
    return refNorm > 0 && Math.abs(norm - refNorm) < x[NORM_TH] * refNorm && Math.abs(dip - x[REF_DIP]) < x[DIP_TH];
  }

  /** Learnt reference norm (µT, 0 = none yet) and dip (rad). */
  get reference(): { norm: number; dip: number } {
    return { norm: this.x[REF_NORM], dip: this.x[REF_DIP] };
  }

  /**
   * Feeds one field sample `magEarth` (µT, 6D earth frame, non-zero) taken one mag period after the
   * last, with the low-passed gyro `gyrLp` rad/s; the factor (0…1) for the heading gain is then
   * {@link gain}, the field's heading {@link heading}. Arguments and results are arrays and fields,
   * not numbers: a call V8 does not inline boxes each number passed or returned (an allocation).
   */
  update(magEarth: Readonly<Vec3>, gyrLp: Readonly<Vec3>): void {
    const x = this.x;
    const dt = x[DT];
    const gyrRate = Math.sqrt(gyrLp[0] * gyrLp[0] + gyrLp[1] * gyrLp[1] + gyrLp[2] * gyrLp[2]);
    x[HEADING] = Math.atan2(magEarth[0], magEarth[1]);
    const norm = Math.sqrt(magEarth[0] * magEarth[0] + magEarth[1] * magEarth[1] + magEarth[2] * magEarth[2]);
    const nd = this.normDip;
    nd[0] = norm;
    const sinDip = magEarth[2] / norm;
    nd[1] = -Math.asin(sinDip > 1 ? 1 : sinDip < -1 ? -1 : sinDip);
    this.filter.step2(nd, nd);
    const n = nd[0];
    const d = nd[1];
    x[NORM] = n;
    x[DIP] = d;
    const normTh = x[NORM_TH], dipTh = x[DIP_TH], minGyr = x[NEW_MIN_GYR], kRef = x[K_REF];
    // Straight-line: every access, comparison and sum runs on every sample, and the branches only
    // pick between values already computed. A branch first taken late (the first match, the first
    // new field) would otherwise hold operations without type feedback, which deoptimise this
    // function and the VQF's update it runs in; both then run unoptimised and are compiled again.
    let refNorm = x[REF_NORM];
    const refDip = x[REF_DIP];
    const match = Math.abs(n - refNorm) < normTh * refNorm;
    const dipMatch = Math.abs(d - refDip) < dipTh;
    const matched = match && dipMatch;
    const rotating = gyrRate >= minGyr;
    let undisturbedT = (x[UNDISTURBED_T] + dt) * (matched ? 1 : 0);
    let verifyT = x[VERIFY_T] + (matched && rotating ? dt : 0);
    const minUndisturbedT = x[MIN_UNDISTURBED_T];
    const settled = undisturbedT >= minUndisturbedT;
    const follows = matched && settled;
    const followedNorm = refNorm + kRef * (n - refNorm);
    const followedDip = refDip + kRef * (d - refDip);
    const wasDisturbed = this.disturbed;
    let disturbed = follows ? false : matched ? wasDisturbed : true;
    refNorm = follows ? followedNorm : refNorm;
    let newRefDip = follows ? followedDip : refDip;

    // A new homogeneous field: steady norm and dip while rotating (without rotation for the first
    // field if firstFieldWithoutRotation).
    const candNorm = x[CAND_NORM];
    const candDip = x[CAND_DIP];
    const candNormMatch = Math.abs(n - candNorm) < normTh * candNorm;
    const candDipMatch = Math.abs(d - candDip) < dipTh;
    const steady = candNormMatch && candDipMatch;
    const noRef = refNorm === 0;
    const freeFirst = this.firstFieldWithoutRotation === true;
    const counts = rotating || (freeFirst && noRef);
    const candT = (x[CAND_T] + (counts ? dt : 0)) * (steady ? 1 : 0);
    const candNormNext = candNorm + kRef * (n - candNorm);
    const candDipNext = candDip + kRef * (d - candDip);
    const newFirstTime = x[NEW_FIRST_TIME];
    const long = candT >= x[NEW_TIME];
    const longFirst = candT >= newFirstTime;
    // A new field accepted after newTime of rotation is verified; the first field (maybe learnt at
    // rest) has to match while rotating first.
    const accept = steady && disturbed === true && (long || (noRef && longFirst));
    verifyT = accept ? (noRef ? 0 : newFirstTime) : verifyT;
    refNorm = accept ? candNormNext : refNorm;
    newRefDip = accept ? candDipNext : newRefDip;
    disturbed = accept ? false : disturbed;
    undisturbedT = accept ? minUndisturbedT : undisturbedT;
    x[CAND_T] = candT;
    x[CAND_NORM] = steady ? candNormNext : n;
    x[CAND_DIP] = steady ? candDipNext : d;
    x[UNDISTURBED_T] = undisturbedT;
    x[VERIFY_T] = verifyT;
    x[REF_NORM] = refNorm;
    x[REF_DIP] = newRefDip;
    this.disturbed = disturbed;

    const rejectT = x[REJECT_T];
    const muting = rejectT <= x[MAX_REJECTION_T];
    const grown = rejectT + dt;
    const paidBack = rejectT - x[REJECTION_FACTOR] * dt;
    const left = paidBack > 0;
    const rejectionGain = x[REJECTION_GAIN];
    x[REJECT_T] = disturbed === true ? (muting ? grown : rejectT) : left ? paidBack : 0;
    const binary = disturbed === true ? (muting ? 0 : rejectionGain) : 1;
    if (this.graded === true) this.gradedTrust();
    else x[TRUST] = binary;
  }

  /** Graded trust from the size of the deviation, the field heading's steadiness and the time since a disturbance. */
  private gradedTrust(): void {
    const x = this.x;
    const n = x[NORM];
    const d = x[DIP];
    const psi = x[HEADING];
    const refNorm = x[REF_NORM];
    // Size: deviation as a ratio of the tolerances; no reference yet means no trusted field.
    // Straight-line, as update.
    const hasRef = refNorm > 0;
    const dn = Math.abs(n - refNorm) / (x[NORM_TH] * refNorm), dd = Math.abs(d - x[REF_DIP]) / x[DIP_TH];
    const larger = dn > dd ? dn : dd;
    const dev = hasRef ? larger : Infinity;
    const full = x[FULL_BELOW], mute = x[MUTE_ABOVE];
    const r = (mute - dev) / x[MUTE_SPAN];
    const ramp = r * r;
    const isFull = dev <= full;
    const inRamp = dev < mute;
    let w = hasRef ? (isFull ? 1 : inRamp ? ramp : 0) : 0;
    // Duration: a disturbance outlasting maxRejectionTime is used at 1/rejectionFactor, as in VQF.
    const floor = x[REJECTION_GAIN];
    const disturbed = this.disturbed === true;
    const outlasting = x[REJECT_T] > x[MAX_REJECTION_T];
    const belowFloor = w < floor;
    w = disturbed && outlasting && belowFloor ? floor : w;
    // Agreement with the gyro: in the gyro-propagated frame a homogeneous field keeps its heading;
    // one that swings with the sensor's rotation does not. Both angles are in (−π, π], so one 2π
    // step wraps their difference and the new mean.
    const var0 = x[HEAD_VAR];
    const mean0 = x[HEAD_MEAN];
    const first = var0 < 0;
    const k = x[K_HEAD];
    const e0 = psi - mean0;
    const e0Hi = e0 > PI, e0Lo = e0 <= -PI;
    const e0Down = e0 - TWO_PI, e0Up = e0 + TWO_PI;
    const e = e0Hi ? e0Down : e0Lo ? e0Up : e0;
    const m0 = mean0 + k * e;
    const m0Hi = m0 > PI, m0Lo = m0 <= -PI;
    const m0Down = m0 - TWO_PI, m0Up = m0 + TWO_PI;
    const m = m0Hi ? m0Down : m0Lo ? m0Up : m0;
    const spread = var0 + k * (e * e - var0);
    x[HEAD_MEAN] = first ? psi : m;
    const headVar = first ? 0 : spread;
    x[HEAD_VAR] = headVar;
    // A reference learnt at rest may be the earth's field plus a magnet on the sensor: until rotation
    // verifies it, deviations say as much about the reference as about the field, so a moderately
    // deviating field is used at reduced gain (its error averages out as the sensor turns).
    const unverifiedGain = x[UNVERIFIED_GAIN];
    const unverified = x[VERIFY_T] < x[NEW_FIRST_TIME];
    const moderate = dev < x[UNVERIFIED_MUTE_ABOVE];
    const belowUnverified = w < unverifiedGain;
    w = hasRef && unverified && moderate && belowUnverified ? unverifiedGain : w;
    if (x[HEADING_SIGMA] > 0) w /= 1 + headVar / x[HEADING_SIGMA2];
    // Trust drops at once and climbs back over trustRecoveryTime.
    const trust = x[TRUST];
    const recovering = x[RECOVERY_T] > 0;
    const stepped = trust + x[RECOVERY_STEP];
    const up = recovering ? stepped : w;
    const capped = up < w ? up : w;
    x[TRUST] = w > trust ? capped : w;
  }

  /**
   * Takes a field of norm `norm` µT and dip `dip` rad, known homogeneous (fitted during rotation),
   * as the verified reference now.
   */
  setReference(norm: number, dip: number): void {
    const x = this.x;
    x[REF_NORM] = norm;
    x[REF_DIP] = dip;
    this.disturbed = false;
    x[UNDISTURBED_T] = x[MIN_UNDISTURBED_T];
    x[VERIFY_T] = x[NEW_FIRST_TIME];
    x[CAND_NORM] = -1;
    x[CAND_T] = 0;
    this.filter.reset();
  }

  reset(): void {
    const x = this.x;
    this.filter.reset();
    this.disturbed = true;
    x[REF_NORM] = 0;
    x[REF_DIP] = 0;
    x[UNDISTURBED_T] = 0;
    x[REJECT_T] = this.muteFromStart ? 0 : x[MAX_REJECTION_T];
    x[CAND_NORM] = -1;
    x[CAND_DIP] = 0;
    x[CAND_T] = 0;
    x[TRUST] = 0;
    x[HEAD_MEAN] = 0;
    x[HEAD_VAR] = -1;
    x[VERIFY_T] = 0;
    x[HEADING] = 0;
    x[NORM] = 0;
    x[DIP] = 0;
  }

  getState(): MagDisturbanceState {
    const x = this.x;
    return {
      disturbed: this.disturbed,
      refNorm: x[REF_NORM],
      refDip: x[REF_DIP],
      undisturbedT: x[UNDISTURBED_T],
      rejectT: x[REJECT_T],
      candidateNorm: x[CAND_NORM],
      candidateDip: x[CAND_DIP],
      candidateT: x[CAND_T],
      trust: x[TRUST],
      headMean: x[HEAD_MEAN],
      headVar: x[HEAD_VAR],
      verifyT: x[VERIFY_T],
      filter: this.filter.getState(),
    };
  }

  setState(s: MagDisturbanceState): void {
    if (!s || typeof s !== 'object') {
      throw new ImuError('IMU_ERR_BAD_OPTION', "option 'state': mag disturbance state is malformed", { option: 'state' });
    }
    const x = this.x;
    this.filter.setState(s.filter);
    this.disturbed = Boolean(s.disturbed);
    x[REF_NORM] = Number(s.refNorm);
    x[REF_DIP] = Number(s.refDip);
    x[UNDISTURBED_T] = Number(s.undisturbedT);
    x[REJECT_T] = Number(s.rejectT);
    x[CAND_NORM] = Number(s.candidateNorm);
    x[CAND_DIP] = Number(s.candidateDip);
    x[CAND_T] = Number(s.candidateT);
    x[TRUST] = Number.isFinite(s.trust) ? s.trust : 0;
    x[HEAD_MEAN] = Number.isFinite(s.headMean) ? s.headMean : 0;
    x[HEAD_VAR] = Number.isFinite(s.headVar) ? s.headVar : -1;
    x[VERIFY_T] = Number.isFinite(s.verifyT) ? s.verifyT : 0;
  }
}
