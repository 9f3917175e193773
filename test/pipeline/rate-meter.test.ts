import { describe, it, expect } from 'vitest';
import { RateMeter } from '../../server/src/pipeline/rate-meter.js';

describe('RateMeter', () => {
  it('measures the rate from device time, over a sliding window', () => {
    const m = new RateMeter(100);
    expect(m.rateHz()).toBe(0);
    for (let i = 0; i < 1000; i++) m.add(i / 1000);
    expect(m.rateHz()).toBeCloseTo(1000, 6);
    for (let i = 0; i < 100; i++) m.add(1 + i / 200);
    expect(m.rateHz()).toBeCloseTo(200, 6);
  });

  it('restarts when the clock goes backwards', () => {
    const m = new RateMeter(10);
    for (let i = 0; i < 10; i++) m.add(5 + i / 100);
    m.add(0);
    expect(m.rateHz()).toBe(0);
    m.add(0.001);
    expect(m.rateHz()).toBeCloseTo(1000, 6);
  });
});
