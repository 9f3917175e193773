/** Measures the sample rate from device timestamps over a sliding window. */

/** Rate in Hz from the last `window` sample times (device clock, s). */
export class RateMeter {
  private readonly times: Float64Array;
  private head = 0;
  private count = 0;

  constructor(window = 512) {
    this.times = new Float64Array(window);
  }

  /** Adds a sample time, s; a clock that goes backwards restarts the window. */
  add(t: number): void {
    if (this.count > 0 && t < this.times[(this.head - 1 + this.times.length) % this.times.length]) this.reset();
    this.times[this.head] = t;
    this.head = (this.head + 1) % this.times.length;
    if (this.count < this.times.length) this.count++;
  }

  /** Samples per second of device time over the window; 0 with fewer than two samples. */
  rateHz(): number {
    if (this.count < 2) return 0;
    const n = this.times.length;
    const newest = this.times[(this.head - 1 + n) % n];
    const oldest = this.times[(this.head - this.count + n) % n];
    const span = newest - oldest;
    return span > 0 ? (this.count - 1) / span : 0;
  }

  /** Forgets all samples. */
  reset(): void {
    this.head = 0;
    this.count = 0;
  }
}
