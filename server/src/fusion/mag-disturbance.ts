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
  filter: ButterworthLowpassState;
}

export class MagDisturbanceDetector {
  private cfg: MagDisturbanceConfig;
  private readonly filter: ButterworthLowpass;
  private readonly normDip: [number, number] = [0, 0];
  private kRef = 0;
  /** Whether the field is judged disturbed now. */
  disturbed = true;
  private refNorm = 0;
  private refDip = 0;
  private undisturbedT = 0;
  private rejectT = 0;
  private candidateNorm = -1;
  private candidateDip = 0;
  private candidateT = 0;

  /** `dt`: mag sample period, s. */
  constructor(cfg: MagDisturbanceConfig, dt: number) {
    this.cfg = { ...cfg };
    this.filter = new ButterworthLowpass(2, cfg.currentTau, dt);
    this.kRef = gainFromTau(cfg.refTau, dt);
    this.rejectT = cfg.muteFromStart ? 0 : cfg.maxRejectionTime;
  }

  /** New settings and/or mag sample period `dt` s. */
  configure(cfg: MagDisturbanceConfig, dt: number): void {
    this.cfg = { ...cfg };
    this.filter.configure(cfg.currentTau, dt);
    this.kRef = gainFromTau(cfg.refTau, dt);
  }

  /** Learnt reference norm (µT, 0 = none yet) and dip (rad). */
  get reference(): { norm: number; dip: number } {
    return { norm: this.refNorm, dip: this.refDip };
  }

  /**
   * Feeds one field sample `magEarth` (µT, 6D earth frame, non-zero) taken `dt` s after the last,
   * with the current low-passed rate norm `gyrRate` rad/s; returns the factor (0…1) for the heading gain.
   */
  update(magEarth: Readonly<Vec3>, dt: number, gyrRate: number): number {
    const c = this.cfg;
    const norm = Math.sqrt(magEarth[0] * magEarth[0] + magEarth[1] * magEarth[1] + magEarth[2] * magEarth[2]);
    this.normDip[0] = norm;
    this.normDip[1] = -Math.asin(Math.max(-1, Math.min(1, magEarth[2] / norm)));
    this.filter.step(this.normDip, this.normDip);
    const n = this.normDip[0];
    const d = this.normDip[1];

    if (Math.abs(n - this.refNorm) < c.normTh * this.refNorm && Math.abs(d - this.refDip) < c.dipTh) {
      this.undisturbedT += dt;
      if (this.undisturbedT >= c.minUndisturbedTime) {
        this.disturbed = false;
        this.refNorm += this.kRef * (n - this.refNorm);
        this.refDip += this.kRef * (d - this.refDip);
      }
    } else {
      this.undisturbedT = 0;
      this.disturbed = true;
    }

    // A new homogeneous field: steady norm and dip while rotating (without rotation for the first
    // field if firstFieldWithoutRotation).
    if (Math.abs(n - this.candidateNorm) < c.normTh * this.candidateNorm && Math.abs(d - this.candidateDip) < c.dipTh) {
      if (gyrRate >= c.newMinGyr || (c.firstFieldWithoutRotation && this.refNorm === 0)) this.candidateT += dt;
      this.candidateNorm += this.kRef * (n - this.candidateNorm);
      this.candidateDip += this.kRef * (d - this.candidateDip);
      if (this.disturbed && (this.candidateT >= c.newTime || (this.refNorm === 0 && this.candidateT >= c.newFirstTime))) {
        this.refNorm = this.candidateNorm;
        this.refDip = this.candidateDip;
        this.disturbed = false;
        this.undisturbedT = c.minUndisturbedTime;
      }
    } else {
      this.candidateT = 0;
      this.candidateNorm = n;
      this.candidateDip = d;
    }

    if (this.disturbed) {
      if (this.rejectT <= c.maxRejectionTime) {
        this.rejectT += dt;
        return 0;
      }
      return 1 / c.rejectionFactor;
    }
    this.rejectT = Math.max(this.rejectT - c.rejectionFactor * dt, 0);
    return 1;
  }

  reset(): void {
    this.filter.reset();
    this.disturbed = true;
    this.refNorm = 0;
    this.refDip = 0;
    this.undisturbedT = 0;
    this.rejectT = this.cfg.muteFromStart ? 0 : this.cfg.maxRejectionTime;
    this.candidateNorm = -1;
    this.candidateDip = 0;
    this.candidateT = 0;
  }

  getState(): MagDisturbanceState {
    return {
      disturbed: this.disturbed,
      refNorm: this.refNorm,
      refDip: this.refDip,
      undisturbedT: this.undisturbedT,
      rejectT: this.rejectT,
      candidateNorm: this.candidateNorm,
      candidateDip: this.candidateDip,
      candidateT: this.candidateT,
      filter: this.filter.getState(),
    };
  }

  setState(s: MagDisturbanceState): void {
    if (!s || typeof s !== 'object') {
      throw new ImuError('IMU_ERR_BAD_OPTION', "option 'state': mag disturbance state is malformed", { option: 'state' });
    }
    this.filter.setState(s.filter);
    this.disturbed = Boolean(s.disturbed);
    this.refNorm = Number(s.refNorm);
    this.refDip = Number(s.refDip);
    this.undisturbedT = Number(s.undisturbedT);
    this.rejectT = Number(s.rejectT);
    this.candidateNorm = Number(s.candidateNorm);
    this.candidateDip = Number(s.candidateDip);
    this.candidateT = Number(s.candidateT);
  }
}
