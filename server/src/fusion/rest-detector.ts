/**
 * Rest detection as in VQF: the sensor is at rest when, for at least `minT` seconds, gyro and
 * accelerometer stay close to their own low-passed values and the low-passed rate is small
 * enough to be a bias (a slow steady rotation is not rest).
 */
import type { Vec3 } from '../math/vec3.js';
import { ButterworthLowpass, type ButterworthLowpassState } from './butterworth-lowpass.js';
import { ImuError } from '../errors.js';
import { doubleArray, doubleZeros } from './double-elements.js';

/** Thresholds in SI units. */
export interface RestDetectorConfig {
  /** Minimum quiet time before rest is declared, s. */
  minT: number;
  /** Time constant of the low-passes the deviations are taken from, s. */
  filterTau: number;
  /** Gyro deviation threshold, rad/s. */
  thGyr: number;
  /** Accelerometer deviation threshold, m/s². */
  thAcc: number;
  /** Largest low-passed rate per axis still taken for bias, rad/s. */
  maxBias: number;
}

/** JSON state of a {@link RestDetector}. */
export interface RestDetectorState {
  rest: boolean;
  restT: number;
  gyrLp: number[];
  accLp: number[];
  gyrFilter: ButterworthLowpassState;
  accFilter: ButterworthLowpassState;
}

// Indices into RestDetector.k: thresholds (squared where compared squared) and the quiet time, doubles
// in one plain array (doubleZeros). Read per sample through a copied cfg object, whose shape follows the values given
// (the VQF's and the pose capture's differ), the update saw several maps and boxed numbers.
const MIN_T = 0, TH_GYR2 = 1, TH_ACC2 = 2, MAX_BIAS = 3, REST_T = 4, SLOTS = 5;

export class RestDetector {
  private readonly k = doubleZeros(SLOTS);
  private readonly gyrFilter: ButterworthLowpass;
  private readonly accFilter: ButterworthLowpass;
  /** Low-passed gyro, rad/s (the bias measurement at rest). */
  readonly gyrLp: Vec3 = doubleArray(0, 0, 0);
  private readonly accLp: Vec3 = doubleArray(0, 0, 0);
  /** Whether the sensor is at rest now. */
  rest = false;

  constructor(cfg: RestDetectorConfig, dt: number) {
    this.gyrFilter = new ButterworthLowpass(3, cfg.filterTau, dt);
    this.accFilter = new ButterworthLowpass(3, cfg.filterTau, dt);
    this.setThresholds(cfg);
  }

  /** New thresholds and/or sample period `dt` s. */
  configure(cfg: RestDetectorConfig, dt: number): void {
    this.gyrFilter.configure(cfg.filterTau, dt);
    this.accFilter.configure(cfg.filterTau, dt);
    this.setThresholds(cfg);
  }

  private setThresholds(cfg: RestDetectorConfig): void {
    const k = this.k;
    k[MIN_T] = cfg.minT;
    k[TH_GYR2] = cfg.thGyr * cfg.thGyr;
    k[TH_ACC2] = cfg.thAcc * cfg.thAcc;
    k[MAX_BIAS] = cfg.maxBias;
  }

  // Both updates are straight-line: every access and comparison runs on every sample, and the
  // branches only pick between values already computed. A branch first taken late (the first rest
  // after a minute of motion) would otherwise hold accesses without type feedback, which deoptimise
  // the VQF's update they are inlined into; it then runs unoptimised for hundreds of samples.

  /** Feeds one gyro sample, rad/s. */
  updateGyr(gyr: Readonly<Vec3>): void {
    const lp = this.gyrLp;
    this.gyrFilter.step3(gyr, lp);
    const dx = gyr[0] - lp[0], dy = gyr[1] - lp[1], dz = gyr[2] - lp[2];
    const k = this.k;
    const steady = dx * dx + dy * dy + dz * dz < k[TH_GYR2];
    const small = Math.max(Math.abs(lp[0]), Math.abs(lp[1]), Math.abs(lp[2])) <= k[MAX_BIAS];
    const quiet = steady && small;
    const was = this.rest;
    k[REST_T] *= quiet ? 1 : 0;
    this.rest = was && quiet;
  }

  /** Feeds one accelerometer sample, m/s², taken `dt` s after the previous one. */
  updateAcc(acc: Readonly<Vec3>, dt: number): void {
    const lp = this.accLp;
    this.accFilter.step3(acc, lp);
    const dx = acc[0] - lp[0], dy = acc[1] - lp[1], dz = acc[2] - lp[2];
    const k = this.k;
    const quiet = dx * dx + dy * dy + dz * dz < k[TH_ACC2];
    const t = (k[REST_T] + dt) * (quiet ? 1 : 0);
    k[REST_T] = t;
    const long = t >= k[MIN_T];
    const was = this.rest;
    this.rest = quiet && (long || was);
  }

  reset(): void {
    this.gyrFilter.reset();
    this.accFilter.reset();
    this.gyrLp.fill(0);
    this.accLp.fill(0);
    this.rest = false;
    this.k[REST_T] = 0;
  }

  getState(): RestDetectorState {
    return {
      rest: this.rest,
      restT: this.k[REST_T],
      gyrLp: [...this.gyrLp],
      accLp: [...this.accLp],
      gyrFilter: this.gyrFilter.getState(),
      accFilter: this.accFilter.getState(),
    };
  }

  setState(s: RestDetectorState): void {
    if (!s || !Array.isArray(s.gyrLp) || s.gyrLp.length !== 3 || !Array.isArray(s.accLp) || s.accLp.length !== 3) {
      throw new ImuError('IMU_ERR_BAD_OPTION', "option 'state': rest detector state is malformed", { option: 'state' });
    }
    this.gyrFilter.setState(s.gyrFilter);
    this.accFilter.setState(s.accFilter);
    for (let i = 0; i < 3; i++) {
      this.gyrLp[i] = Number(s.gyrLp[i]);
      this.accLp[i] = Number(s.accLp[i]);
    }
    this.rest = Boolean(s.rest);
    this.k[REST_T] = Number(s.restT);
  }
}
