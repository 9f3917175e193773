/**
 * A Clock for tests: time moves only when the test advances it, and timers fire in due order with
 * `now()` equal to their due time, so schedules can be asserted exactly.
 */
import type { Clock, TimerHandle } from '../../server/src/clock.js';

interface Timer {
  id: number;
  due: number;
  every: number | null;
  fn: () => void;
}

export class FakeClock implements Clock {
  private t: number;
  private seq = 0;
  private readonly timers = new Map<number, Timer>();

  constructor(startMs = 0) {
    this.t = startMs;
  }

  now(): number {
    return this.t;
  }

  setTimeout(fn: () => void, ms: number): TimerHandle {
    return this.add(fn, ms, null);
  }

  clearTimeout(handle: TimerHandle): void {
    this.timers.delete(handle as unknown as number);
  }

  setInterval(fn: () => void, ms: number): TimerHandle {
    return this.add(fn, ms, Math.max(1, ms));
  }

  clearInterval(handle: TimerHandle): void {
    this.timers.delete(handle as unknown as number);
  }

  /** Due times (ms) of the pending timers, soonest first. */
  pending(): number[] {
    return [...this.timers.values()].map((t) => t.due).sort((a, b) => a - b);
  }

  /** Moves time forward by `ms`, firing every timer due on the way at its due time. */
  advance(ms: number): void {
    const end = this.t + ms;
    for (let next = this.nextDue(end); next !== null; next = this.nextDue(end)) this.fire(next);
    this.t = end;
  }

  /** Moves time forward by `ms` without firing anything, as a busy event loop would; due timers fire at the next advance. */
  stall(ms: number): void {
    this.t += ms;
  }

  /** Moves to the next pending timer and fires it; false when none is pending. */
  next(): boolean {
    const t = this.nextDue(Infinity);
    if (t === null) return false;
    this.fire(t);
    return true;
  }

  /**
   * Like {@link advance}, but lets promises and I/O callbacks run (one macrotask turn) before and
   * after each timer, for code whose timers start asynchronous work (opening a port, reading a file).
   */
  async advanceAsync(ms: number): Promise<void> {
    const end = this.t + ms;
    await settle();
    for (let next = this.nextDue(end); next !== null; next = this.nextDue(end)) {
      this.fire(next);
      await settle();
    }
    this.t = end;
  }

  private add(fn: () => void, ms: number, every: number | null): TimerHandle {
    const id = ++this.seq;
    // Like Node: a delay below 1 ms (or not a number) is 1 ms.
    const delay = Number.isFinite(ms) && ms >= 1 ? ms : 1;
    this.timers.set(id, { id, due: this.t + delay, every, fn });
    return id as unknown as TimerHandle;
  }

  private nextDue(limit: number): Timer | null {
    let best: Timer | null = null;
    for (const t of this.timers.values()) {
      if (t.due <= limit && (best === null || t.due < best.due || (t.due === best.due && t.id < best.id))) best = t;
    }
    return best;
  }

  private fire(timer: Timer): void {
    // A timer overdue after a stall fires late, at the current time, as Node's would.
    this.t = Math.max(this.t, timer.due);
    if (timer.every === null) this.timers.delete(timer.id);
    else timer.due += timer.every;
    timer.fn();
  }
}

/** One turn of the event loop: pending promise jobs and ready I/O callbacks run. */
export function settle(): Promise<void> {
  return new Promise((r) => setImmediate(r));
}
