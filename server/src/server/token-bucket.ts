/** A token bucket rate limiter (one per WebSocket client). */

/** Allows `ratePerS` events per second on average with bursts of up to `burst`. */
export class TokenBucket {
  private tokens: number;
  private last: number;

  /** `ratePerS` tokens/s refill, `burst` capacity; `now` is a ms clock (injectable for tests). */
  constructor(
    private readonly ratePerS: number,
    private readonly burst: number,
    private readonly now: () => number = () => performance.now(),
  ) {
    this.tokens = burst;
    this.last = now();
  }

  /** Takes one token; false when none is left (the event should be refused). */
  take(): boolean {
    const t = this.now();
    this.tokens = Math.min(this.burst, this.tokens + ((t - this.last) / 1000) * this.ratePerS);
    this.last = t;
    if (this.tokens < 1) return false;
    this.tokens -= 1;
    return true;
  }
}
