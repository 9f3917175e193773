/**
 * Start-up gyro bias: collects samples in windows; the first window over which both gyro and
 * accelerometer stay still (standard deviation per axis below thresholds) gives the bias as the
 * mean gyro rate. A window with motion is dropped and collection starts again.
 */
import { checkOption } from '../errors.js';
import { vec3Copy, vec3IsFinite, type Vec3 } from '../math/vec3.js';

/** Params of {@link StartupGyroBias}. */
export interface StartupGyroBiasParams {
  /** Length of the still window, s, > 0; default 1. */
  windowS: number;
  /** Largest gyro standard deviation per axis still counted as still, rad/s, > 0; default 0.01 (≈ 0.6 °/s). */
  gyroStdMax: number;
  /** Largest accelerometer standard deviation per axis still counted as still, m/s², > 0; default 0.1. */
  accStdMax: number;
}

export const DEFAULT_STARTUP_GYRO_BIAS_PARAMS: Readonly<StartupGyroBiasParams> = Object.freeze({
  windowS: 1,
  gyroStdMax: 0.01,
  accStdMax: 0.1,
});

/** `collecting`: window in progress; `moving`: the last window had motion (collecting again); `done`: bias known. */
export type GyroBiasStatus = 'collecting' | 'moving' | 'done';

/** Estimates the gyro bias while the device is still at start-up. */
export class StartupGyroBias {
  private readonly params: StartupGyroBiasParams;
  private status: GyroBiasStatus = 'collecting';
  private readonly bias: Vec3 = [0, 0, 0];
  /** Sums over the window of (x − ref) and (x − ref)², gyro then acc; the first sample is the reference (no cancellation). */
  private readonly ref = new Float64Array(6);
  private readonly sum = new Float64Array(6);
  private readonly sumSq = new Float64Array(6);
  private count = 0;
  private elapsed = 0;

  constructor(params?: Partial<StartupGyroBiasParams>) {
    this.params = { ...DEFAULT_STARTUP_GYRO_BIAS_PARAMS, ...params };
    for (const key of ['windowS', 'gyroStdMax', 'accStdMax'] as const) {
      const v = this.params[key];
      checkOption(typeof v === 'number' && Number.isFinite(v) && v > 0, key, 'must be a finite number > 0');
    }
  }

  /** Adds one sample (rad/s, m/s², s since the previous one); returns the status. Non-finite samples are skipped. */
  update(gyr: Readonly<Vec3>, acc: Readonly<Vec3>, dt: number): GyroBiasStatus {
    if (this.status === 'done') return this.status;
    // Time runs on through skipped samples: the window is a span of device time.
    if (this.count > 0 && dt > 0 && Number.isFinite(dt)) this.elapsed += dt;
    if (!vec3IsFinite(gyr) || !vec3IsFinite(acc)) return this.status;
    if (this.count === 0) {
      for (let i = 0; i < 3; i++) {
        this.ref[i] = gyr[i];
        this.ref[i + 3] = acc[i];
      }
    }
    for (let i = 0; i < 6; i++) {
      const d = (i < 3 ? gyr[i] : acc[i - 3]) - this.ref[i];
      this.sum[i] += d;
      this.sumSq[i] += d * d;
    }
    this.count++;
    if (this.elapsed >= this.params.windowS) this.closeWindow();
    return this.status;
  }

  /** Current status. */
  getStatus(): GyroBiasStatus {
    return this.status;
  }

  /** The bias, rad/s, sensor frame, or null until `done`. */
  getBias(out: Vec3 = [0, 0, 0]): Vec3 | null {
    return this.status === 'done' ? vec3Copy(this.bias, out) : null;
  }

  /** Starts over (e.g. the `b` command: measure the bias again). */
  reset(): void {
    this.status = 'collecting';
    this.startWindow();
  }

  private closeWindow(): void {
    const n = this.count;
    let still = true;
    for (let i = 0; i < 6; i++) {
      const mean = this.sum[i] / n;
      const variance = Math.max(0, this.sumSq[i] / n - mean * mean);
      const max = i < 3 ? this.params.gyroStdMax : this.params.accStdMax;
      if (variance > max * max) still = false;
    }
    if (still) {
      for (let i = 0; i < 3; i++) this.bias[i] = this.ref[i] + this.sum[i] / n;
      this.status = 'done';
    } else {
      this.status = 'moving';
    }
    this.startWindow();
  }

  private startWindow(): void {
    this.sum.fill(0);
    this.sumSq.fill(0);
    this.count = 0;
    this.elapsed = 0;
  }
}
