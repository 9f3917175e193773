import { describe, it, expect } from 'vitest';
import { GyroBiasEstimator } from '../../server/src/fusion/gyro-bias-estimator.js';

const DEG = Math.PI / 180;
const CFG = {
  motion: true, rest: true, tauAcc: 3, sigmaInit: 0.5 * DEG, forgettingTime: 100, clip: 2 * DEG,
  sigmaMotion: 0.1 * DEG, verticalForgettingFactor: 1e-4, sigmaRest: 0.03 * DEG,
};

describe('GyroBiasEstimator', () => {
  it('converges to the low-passed rate at rest, shrinking its uncertainty', () => {
    const b = new GyroBiasEstimator(CFG, 0.01);
    const s0 = b.sigma;
    expect(s0).toBeCloseTo(0.5 * DEG, 9);
    const target = [0.01, -0.005, 0.002] as const;
    for (let i = 0; i < 3000; i++) b.update([1, 0, 0, 0], [0, 0, 1], true, [...target]);
    for (let k = 0; k < 3; k++) expect(Math.abs(b.bias[k] - target[k])).toBeLessThan(1e-4);
    expect(b.sigma).toBeLessThan(s0 / 5);
  });

  it('clips the bias to ±clip', () => {
    const b = new GyroBiasEstimator(CFG, 0.01);
    for (let i = 0; i < 3000; i++) b.update([1, 0, 0, 0], [0, 0, 1], true, [1, -1, 0]);
    expect(b.bias[0]).toBeCloseTo(2 * DEG, 9);
    expect(b.bias[1]).toBeCloseTo(-2 * DEG, 9);
  });

  it('in motion, reads a horizontal correction demand as bias (earth x ← −acc_y/dt)', () => {
    const b = new GyroBiasEstimator({ ...CFG, rest: false }, 0.01);
    // A steady correction of 1e-5 rad per step about earth x is what a bias of +1e-3 rad/s would need undone.
    for (let i = 0; i < 20000; i++) b.update([1, 0, 0, 0], [0, -1e-5, 1], false, [0, 0, 0]);
    expect(b.bias[0]).toBeGreaterThan(5e-4);
    expect(Math.abs(b.bias[1])).toBeLessThan(1e-5);
    expect(Math.abs(b.bias[2])).toBeLessThan(1e-5);
  });
});
