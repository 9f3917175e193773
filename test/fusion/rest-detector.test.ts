import { describe, it, expect } from 'vitest';
import { RestDetector } from '../../server/src/fusion/rest-detector.js';

const CFG = { minT: 1.5, filterTau: 0.5, thGyr: 2 * Math.PI / 180, thAcc: 0.5, maxBias: 2 * Math.PI / 180 };

function run(d: RestDetector, seconds: number, gyr: (t: number) => [number, number, number], acc: (t: number) => [number, number, number]): boolean[] {
  const flags: boolean[] = [];
  for (let i = 0; i < seconds * 100; i++) {
    d.updateGyr(gyr(i * 0.01));
    d.updateAcc(acc(i * 0.01), 0.01);
    flags.push(d.rest);
  }
  return flags;
}

describe('RestDetector', () => {
  it('declares rest after minT of quiet, not before', () => {
    const d = new RestDetector(CFG, 0.01);
    const f = run(d, 3, () => [0.01, 0, 0], () => [0, 0, 9.81]);
    expect(f[140]).toBe(false);
    expect(f[160]).toBe(true);
    expect(d.gyrLp[0]).toBeCloseTo(0.01, 9);
  });

  it('ends rest on a gyro or accelerometer jump, and ignores a steady rotation above maxBias', () => {
    const d = new RestDetector(CFG, 0.01);
    run(d, 3, () => [0, 0, 0], () => [0, 0, 9.81]);
    expect(run(d, 0.05, () => [0.5, 0, 0], () => [0, 0, 9.81]).at(-1)).toBe(false);
    run(d, 3, () => [0, 0, 0], () => [0, 0, 9.81]);
    expect(run(d, 0.05, () => [0, 0, 0], () => [2, 0, 9.81]).at(-1)).toBe(false);
    const slow = new RestDetector(CFG, 0.01);
    expect(run(slow, 5, () => [0, 0, 0.1], () => [0, 0, 9.81]).some((r) => r)).toBe(false);
  });
});
