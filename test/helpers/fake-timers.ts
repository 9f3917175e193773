/** A manual clock for code that takes a `LinkTimers`-style timer seam: time moves only by `advance`. */
export class FakeTimers {
  now = 0;
  private next = 1;
  private readonly due = new Map<number, { at: number; fn: () => void }>();

  readonly setTimeout = (fn: () => void, ms: number): unknown => {
    const id = this.next++;
    this.due.set(id, { at: this.now + ms, fn });
    return id;
  };

  readonly clearTimeout = (h: unknown): void => {
    this.due.delete(h as number);
  };

  /** Runs every timer due within the next `ms`, in time order. */
  advance(ms: number): void {
    const end = this.now + ms;
    for (;;) {
      let first: [number, { at: number; fn: () => void }] | null = null;
      for (const e of this.due) if (e[1].at <= end && (first === null || e[1].at < first[1].at)) first = e;
      if (first === null) break;
      this.due.delete(first[0]);
      this.now = first[1].at;
      first[1].fn();
    }
    this.now = end;
  }

  /** Timers still scheduled. */
  get pending(): number {
    return this.due.size;
  }
}
