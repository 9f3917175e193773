/**
 * A token bucket for log lines with a summary: `burst` lines at once, `perS` sustained; a line
 * beyond is counted, and once a token is back `summarise(n)` is called with how many were held
 * back, so a flood becomes a few lines and one count instead of silence or a torrent.
 */
import type { Clock, TimerHandle } from '../clock.js';
import { checkOption } from '../errors.js';

/** See the file header. */
export class LineBudget {
  private tokens: number;
  private lastMs: number;
  private held = 0;
  private timer: TimerHandle | null = null;
  /** Lines held back since start. */
  heldTotal = 0;

  constructor(
    private readonly perS: number,
    private readonly burst: number,
    private readonly clock: Clock,
    private readonly summarise: (held: number) => void,
  ) {
    checkOption(Number.isFinite(perS) && perS > 0, 'perS', 'must be a finite number > 0');
    checkOption(Number.isInteger(burst) && burst >= 1, 'burst', 'must be an integer ≥ 1');
    this.tokens = burst;
    this.lastMs = clock.now();
  }

  /** True when the line may go out now; false when it is held back (counted for the summary). */
  offer(): boolean {
    this.refill();
    if (this.tokens >= 1) {
      this.tokens--;
      return true;
    }
    this.held++;
    this.heldTotal++;
    this.timer ??= this.clock.setTimeout(() => this.flush(), Math.ceil(1000 / this.perS));
    return false;
  }

  /** Cancels a pending summary. */
  close(): void {
    if (this.timer !== null) this.clock.clearTimeout(this.timer);
    this.timer = null;
  }

  private refill(): void {
    const now = this.clock.now();
    this.tokens = Math.min(this.burst, this.tokens + ((now - this.lastMs) * this.perS) / 1000);
    this.lastMs = now;
  }

  private flush(): void {
    this.timer = null;
    if (this.held === 0) return;
    // The summary spends a token too, so summaries cannot flood either.
    this.refill();
    this.tokens = Math.max(0, this.tokens - 1);
    const n = this.held;
    this.held = 0;
    this.summarise(n);
  }
}
