/**
 * Second-order Butterworth low-pass over a fixed number of channels, with a mean-initialised start:
 * for the first `tau` seconds it outputs the running mean of its input and then starts in steady
 * state at that mean, so the output is right from the first sample instead of ringing up from 0.
 */
import { ImuError } from '../errors.js';
import { doubleZeros } from './double-elements.js';

/** JSON state of a {@link ButterworthLowpass}. */
export interface ButterworthLowpassState {
  /** Direct-form-II-transposed states, two per channel. */
  z: number[];
  /** Per-channel sums during the start-up averaging. */
  sum: number[];
  /** Samples averaged so far (0 once running). */
  count: number;
  /** Seconds averaged so far. */
  elapsed: number;
  /** Whether the start-up averaging is over. */
  running: boolean;
}

export class ButterworthLowpass {
  readonly channels: number = 1;
  private tau = 0;
  private dt = 0;
  private b0 = 1;
  private b1 = 0;
  private b2 = 0;
  private a1 = 0;
  private a2 = 0;
  private readonly z: number[];
  private readonly sum: number[];
  private count = 0;
  private elapsed = 0;
  private running = false;

  /** `channels` ≥ 1, time constant `tau` s (0 = pass-through), sample period `dt` s. */
  constructor(channels: number, tau: number, dt: number) {
    this.channels = channels;
    this.tau = tau;
    this.z = doubleZeros(2 * channels);
    this.sum = doubleZeros(channels);
    this.configure(tau, dt);
  }

  /** Sets time constant `tau` s and sample period `dt` s; recomputes coefficients (state kept). */
  configure(tau: number, dt: number): void {
    this.tau = tau;
    this.dt = dt;
    if (!(tau > 0)) {
      // Pass-through: no state; a later tau > 0 starts with the averaging again.
      this.b0 = 1;
      this.b1 = this.b2 = this.a1 = this.a2 = 0;
      this.reset();
      return;
    }
    // Bilinear transform of a 2nd-order Butterworth with cut-off fc = √2 / (2π τ).
    const fc = Math.SQRT2 / (2 * Math.PI) / tau;
    const c = Math.tan(Math.PI * fc * dt);
    const d = c * c + Math.SQRT2 * c + 1;
    this.b0 = (c * c) / d;
    this.b1 = 2 * this.b0;
    this.b2 = this.b0;
    this.a1 = (2 * (c * c - 1)) / d;
    this.a2 = (1 - Math.SQRT2 * c + c * c) / d;
  }

  /** Current sample period, s. */
  get period(): number {
    return this.dt;
  }

  /** Filters one sample `x` (length ≥ channels) into `out`; non-allocating. */
  step(x: ArrayLike<number>, out: { [i: number]: number }): void {
    if (this.running === false) {
      this.startStep(x, out);
      return;
    }
    const n = this.channels;
    const z = this.z;
    const b0 = this.b0, b1 = this.b1, b2 = this.b2, a1 = this.a1, a2 = this.a2;
    for (let i = 0, j = 0; i < n; i++, j += 2) {
      const xi = x[i];
      const y = b0 * xi + z[j];
      z[j] = b1 * xi - a1 * y + z[j + 1];
      z[j + 1] = b2 * xi - a2 * y;
      out[i] = y;
    }
  }

  /**
   * {@link step} of a 2-channel filter, unrolled: the VQF steps its 2- and 3-channel filters six
   * times per sample, where the loop's counters and checks cost as much as the filtering.
   */
  step2(x: ArrayLike<number>, out: { [i: number]: number }): void {
    if (this.channels !== 2) throw wrongChannels(2, this.channels);
    if (this.running === false) {
      this.startStep(x, out);
      return;
    }
    const z = this.z;
    const b0 = this.b0, b1 = this.b1, b2 = this.b2, a1 = this.a1, a2 = this.a2;
    const x0 = x[0], x1 = x[1];
    const y0 = b0 * x0 + z[0];
    z[0] = b1 * x0 - a1 * y0 + z[1];
    z[1] = b2 * x0 - a2 * y0;
    const y1 = b0 * x1 + z[2];
    z[2] = b1 * x1 - a1 * y1 + z[3];
    z[3] = b2 * x1 - a2 * y1;
    out[0] = y0;
    out[1] = y1;
  }

  /** {@link step} of a 3-channel filter, unrolled (see {@link step2}). */
  step3(x: ArrayLike<number>, out: { [i: number]: number }): void {
    if (this.channels !== 3) throw wrongChannels(3, this.channels);
    if (this.running === false) {
      this.startStep(x, out);
      return;
    }
    const z = this.z;
    const b0 = this.b0, b1 = this.b1, b2 = this.b2, a1 = this.a1, a2 = this.a2;
    const x0 = x[0], x1 = x[1], x2 = x[2];
    const y0 = b0 * x0 + z[0];
    z[0] = b1 * x0 - a1 * y0 + z[1];
    z[1] = b2 * x0 - a2 * y0;
    const y1 = b0 * x1 + z[2];
    z[2] = b1 * x1 - a1 * y1 + z[3];
    z[3] = b2 * x1 - a2 * y1;
    const y2 = b0 * x2 + z[4];
    z[4] = b1 * x2 - a1 * y2 + z[5];
    z[5] = b2 * x2 - a2 * y2;
    out[0] = y0;
    out[1] = y1;
    out[2] = y2;
  }

  /** {@link step} of a 9-channel filter (a 3×3 matrix), unrolled (see {@link step2}). */
  step9(x: ArrayLike<number>, out: { [i: number]: number }): void {
    if (this.channels !== 9) throw wrongChannels(9, this.channels);
    if (this.running === false) {
      this.startStep(x, out);
      return;
    }
    const z = this.z;
    const b0 = this.b0, b1 = this.b1, b2 = this.b2, a1 = this.a1, a2 = this.a2;
    const x0 = x[0], x1 = x[1], x2 = x[2], x3 = x[3], x4 = x[4], x5 = x[5], x6 = x[6], x7 = x[7], x8 = x[8];
    const y0 = b0 * x0 + z[0];
    z[0] = b1 * x0 - a1 * y0 + z[1];
    z[1] = b2 * x0 - a2 * y0;
    const y1 = b0 * x1 + z[2];
    z[2] = b1 * x1 - a1 * y1 + z[3];
    z[3] = b2 * x1 - a2 * y1;
    const y2 = b0 * x2 + z[4];
    z[4] = b1 * x2 - a1 * y2 + z[5];
    z[5] = b2 * x2 - a2 * y2;
    const y3 = b0 * x3 + z[6];
    z[6] = b1 * x3 - a1 * y3 + z[7];
    z[7] = b2 * x3 - a2 * y3;
    const y4 = b0 * x4 + z[8];
    z[8] = b1 * x4 - a1 * y4 + z[9];
    z[9] = b2 * x4 - a2 * y4;
    const y5 = b0 * x5 + z[10];
    z[10] = b1 * x5 - a1 * y5 + z[11];
    z[11] = b2 * x5 - a2 * y5;
    const y6 = b0 * x6 + z[12];
    z[12] = b1 * x6 - a1 * y6 + z[13];
    z[13] = b2 * x6 - a2 * y6;
    const y7 = b0 * x7 + z[14];
    z[14] = b1 * x7 - a1 * y7 + z[15];
    z[15] = b2 * x7 - a2 * y7;
    const y8 = b0 * x8 + z[16];
    z[16] = b1 * x8 - a1 * y8 + z[17];
    z[17] = b2 * x8 - a2 * y8;
    out[0] = y0;
    out[1] = y1;
    out[2] = y2;
    out[3] = y3;
    out[4] = y4;
    out[5] = y5;
    out[6] = y6;
    out[7] = y7;
    out[8] = y8;
  }

  /** {@link step} before the filter runs: pass-through (tau 0) or the start-up averaging. */
  private startStep(x: ArrayLike<number>, out: { [i: number]: number }): void {
    const n = this.channels;
    if (!(this.tau > 0)) {
      for (let i = 0; i < n; i++) out[i] = x[i];
      return;
    }
    this.count++;
    this.elapsed += this.dt;
    for (let i = 0; i < n; i++) {
      this.sum[i] += x[i];
      out[i] = this.sum[i] / this.count;
    }
    if (this.elapsed >= this.tau) {
      for (let i = 0; i < n; i++) this.initialise(i, out[i]);
      this.running = true;
      this.count = 0;
      this.elapsed = 0;
      this.sum.fill(0);
    }
  }

  /** Steady state for a constant input `v` on channel `i`. */
  private initialise(i: number, v: number): void {
    this.z[2 * i] = v * (1 - this.b0);
    this.z[2 * i + 1] = v * (this.b2 - this.a2);
  }

  /** Back to the start-up averaging. */
  reset(): void {
    this.z.fill(0);
    this.sum.fill(0);
    this.count = 0;
    this.elapsed = 0;
    this.running = false;
  }

  getState(): ButterworthLowpassState {
    return { z: Array.from(this.z), sum: Array.from(this.sum), count: this.count, elapsed: this.elapsed, running: this.running };
  }

  /** Restores a state from {@link getState}; throws `IMU_ERR_BAD_OPTION` on a shape mismatch. */
  setState(s: ButterworthLowpassState): void {
    if (!s || !Array.isArray(s.z) || s.z.length !== 2 * this.channels || !Array.isArray(s.sum) || s.sum.length !== this.channels) {
      throw new ImuError('IMU_ERR_BAD_OPTION', `option 'state': low-pass state needs ${2 * this.channels} z and ${this.channels} sum values`, { option: 'state' });
    }
    for (let i = 0; i < this.z.length; i++) this.z[i] = Number(s.z[i]);
    for (let i = 0; i < this.sum.length; i++) this.sum[i] = Number(s.sum[i]);
    this.count = Number(s.count);
    this.elapsed = Number(s.elapsed);
    this.running = Boolean(s.running);
    if (!(this.tau > 0)) this.reset();
  }
}

/** The error of a step2/3/9 call on a filter of another channel count (out of line: it keeps the steps small enough for V8 to inline). */
function wrongChannels(step: number, channels: number): ImuError {
  return new ImuError('IMU_ERR_BAD_OPTION', `step${step} on a ${channels}-channel low-pass`);
}
