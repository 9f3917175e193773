import { describe, it, expect } from 'vitest';
import { performance } from 'node:perf_hooks';
import { Pacer } from '../../server/src/sources/pacer.js';

const sleep = (ms: number): Promise<void> => new Promise((r) => setTimeout(r, ms));

describe('Pacer', () => {
  it('emits items on a media clock that does not drift with timer lateness', async () => {
    const due: number[] = [];
    const lateness: number[] = [];
    let next = 0;
    const t0 = performance.now();
    const pacer = new Pacer((media) => {
      while (next <= media) {
        due.push(next);
        lateness.push((performance.now() - t0) / 1000 - next);
        next += 0.001;
      }
      return next;
    });
    pacer.start(0);
    await sleep(500);
    pacer.stop();
    const elapsed = (performance.now() - t0) / 1000;
    // Everything due by now was emitted, nothing early: the count follows the clock, not the ticks.
    expect(due.length).toBeGreaterThan(elapsed * 1000 - 30);
    expect(due.length).toBeLessThanOrEqual(Math.floor(elapsed * 1000) + 2);
    expect(Math.min(...lateness)).toBeGreaterThanOrEqual(-1e-3);
  });

  it('freezes on pause, resumes where it was, and scales with speed', async () => {
    const pacer = new Pacer((m) => m + 1);
    pacer.start(5);
    pacer.pause();
    const frozen = pacer.mediaTime();
    await sleep(60);
    expect(pacer.mediaTime()).toBe(frozen);
    expect(pacer.isPaused()).toBe(true);
    pacer.resume();
    expect(pacer.mediaTime()).toBeCloseTo(frozen, 2);
    pacer.stop();
    const p2 = new Pacer((m) => m + 0.05);
    p2.start(0);
    p2.setSpeed(4);
    await sleep(100);
    const m = p2.mediaTime();
    p2.stop();
    expect(m).toBeGreaterThan(0.4 * 0.7);
    expect(m).toBeLessThan(0.4 * 1.3 + 0.05);
    expect(() => p2.setSpeed(0.01)).toThrow(/speed/);
  });

  it('slips rather than floods after the event loop stalls', async () => {
    let emitted = 0;
    let next = 0;
    const pacer = new Pacer(
      (media) => {
        while (next <= media) {
          emitted++;
          next += 0.001;
        }
        return next;
      },
      { maxLagS: 0.05 },
    );
    pacer.start(0);
    const until = performance.now() + 300;
    while (performance.now() < until) {
      // busy: the timer cannot fire
    }
    await sleep(5);
    pacer.stop();
    expect(emitted).toBeLessThan(120);
  });
});
