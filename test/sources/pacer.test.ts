import { describe, it, expect } from 'vitest';
import { Pacer } from '../../server/src/sources/pacer.js';
import { FakeClock } from '../helpers/fake-clock.js';

/** A pacer over items every `periodS`; records (clock ms, media s) of each step and the items emitted. */
function itemPacer(clock: FakeClock, periodS: number, options: { tickMs?: number; maxLagS?: number; speed?: number } = {}) {
  const steps: Array<[number, number]> = [];
  const items: number[] = [];
  let next = 0;
  const pacer = new Pacer(
    (media) => {
      steps.push([clock.now(), media]);
      while (next <= media) {
        items.push(next);
        next = Math.round((next + periodS) * 1e9) / 1e9;
      }
      return next;
    },
    { ...options, clock },
  );
  return { pacer, steps, items };
}

describe('Pacer', () => {
  it('steps exactly when the next item is due, on a clock that does not count ticks', () => {
    const clock = new FakeClock(1000);
    const { pacer, steps, items } = itemPacer(clock, 0.01);
    pacer.start(0);
    expect(steps.map(([t]) => t)).toEqual([1000]);
    expect(steps[0][1]).toBeCloseTo(0, 6);
    clock.advance(50);
    expect(steps.map(([t]) => t)).toEqual([1000, 1010, 1020, 1030, 1040, 1050]);
    expect(items).toEqual([0, 0.01, 0.02, 0.03, 0.04, 0.05]);
    expect(clock.pending()).toEqual([1060]);
    pacer.stop();
    expect(clock.pending()).toEqual([]);
  });

  it('coalesces items due within one tick into one step', () => {
    const clock = new FakeClock();
    const { pacer, steps, items } = itemPacer(clock, 0.001, { tickMs: 5 });
    pacer.start(0);
    clock.advance(20);
    expect(steps.map(([t]) => t)).toEqual([0, 5, 10, 15, 20]);
    expect(items.length).toBe(21);
    pacer.stop();
  });

  it('freezes on pause, resumes where it was, and scales with speed', () => {
    const clock = new FakeClock();
    const { pacer, steps } = itemPacer(clock, 0.1);
    pacer.start(5);
    clock.advance(250);
    pacer.pause();
    expect(pacer.mediaTime()).toBe(5.25);
    expect(clock.pending()).toEqual([]);
    clock.advance(1000);
    expect(pacer.mediaTime()).toBe(5.25);
    expect(pacer.isPaused()).toBe(true);
    pacer.resume();
    expect(pacer.mediaTime()).toBe(5.25);
    // The item due at 5.3 s of media time comes 50 ms after the resume.
    expect(clock.pending()).toEqual([1300]);
    pacer.setSpeed(4);
    expect(clock.pending()).toEqual([1263]); // ceil(12.5 ms)
    clock.advance(400);
    expect(pacer.mediaTime()).toBeCloseTo(5.25 + 1.6, 9);
    // After the speed change the 0.1 s items come every 25 ms of clock time (the first at ceil(12.5)).
    expect(steps.filter(([t]) => t > 1250).map(([t]) => t)).toEqual(Array.from({ length: 16 }, (_, k) => 1263 + 25 * k));
    expect(() => pacer.setSpeed(0.01)).toThrow(/speed/);
    pacer.stop();
  });

  it('slips rather than floods after a stall: at most maxLagS of backlog at once', () => {
    const clock = new FakeClock();
    const { pacer, items } = itemPacer(clock, 0.001, { maxLagS: 0.05 });
    pacer.start(0);
    expect(clock.pending()).toEqual([1]);
    // The event loop is busy for 300 ms: the timer due at 1 ms fires at 300 ms.
    clock.stall(300);
    clock.advance(0);
    // The step that ran late emitted items up to 51 ms of media time (0 .. 0.051), not 300.
    expect(items.length).toBe(52);
    expect(pacer.mediaTime()).toBeCloseTo(0.051, 9);
    pacer.stop();
  });

  it('ends by itself when the step has no more items', () => {
    const clock = new FakeClock();
    let calls = 0;
    const pacer = new Pacer((m) => (++calls < 3 ? m + 0.002 : null), { clock });
    pacer.start(0);
    clock.advance(10);
    expect(calls).toBe(3);
    expect(pacer.isRunning()).toBe(false);
    expect(clock.pending()).toEqual([]);
  });
});
