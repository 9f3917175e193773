import { describe, it, expect } from 'vitest';
import { gainFromTau } from '../../server/src/fusion/first-order-gain.js';

describe('gainFromTau', () => {
  it('is 1 − exp(−dt/τ), and 1 for τ ≤ 0', () => {
    expect(gainFromTau(1, 1)).toBeCloseTo(1 - Math.exp(-1), 15);
    expect(gainFromTau(9, 0.01)).toBeCloseTo(0.01 / 9, 5);
    expect(gainFromTau(0, 0.01)).toBe(1);
  });
});
