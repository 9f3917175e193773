import { describe, it, expect } from 'vitest';
import { StartupGyroBias } from '../../server/src/calibration/gyro-bias.js';
import type { Vec3 } from '../../server/src/math/vec3.js';

const BIAS: Vec3 = [0.012, -0.021, 0.004];
/** Deterministic zero-mean noise in [−a, a]. */
function noise(i: number, a: number): number {
  return a * Math.sin(i * 12.9898 + 78.233 * Math.cos(i));
}

describe('StartupGyroBias', () => {
  it('reports the bias of a still, biased gyro after one window', () => {
    const est = new StartupGyroBias({ windowS: 1 });
    let status = est.getStatus();
    let i = 0;
    for (; i < 2000 && status !== 'done'; i++) {
      status = est.update([BIAS[0] + noise(i, 0.003), BIAS[1] + noise(i + 1, 0.003), BIAS[2] + noise(i + 2, 0.003)], [noise(i, 0.02), noise(i + 5, 0.02), 9.81], 0.005);
    }
    expect(status).toBe('done');
    expect(i).toBe(201); // 200 intervals of 5 ms
    const b = est.getBias() as Vec3;
    for (let k = 0; k < 3; k++) expect(b[k]).toBeCloseTo(BIAS[k], 3);
  });

  it('reports moving while the device turns or shakes, then done once still', () => {
    const est = new StartupGyroBias({ windowS: 0.5 });
    const seen = new Set<string>();
    for (let i = 0; i < 300; i++) seen.add(est.update([0.5 * Math.sin(i / 10), 0, 0], [0, 0, 9.81], 0.005));
    expect(seen.has('moving')).toBe(true);
    expect(est.getBias()).toBeNull();
    // Shaking: the gyro still, the accelerometer not.
    est.reset();
    for (let i = 0; i < 150; i++) est.update(BIAS, [2 * Math.sin(i), 0, 9.81], 0.005);
    expect(est.getStatus()).toBe('moving');
    // The window that straddles the shaking is dropped too; the next one is still.
    for (let i = 0; i < 250; i++) est.update(BIAS, [0, 0, 9.81], 0.005);
    expect(est.getStatus()).toBe('done');
    expect(est.getBias()).toEqual(BIAS);
  });

  it('skips non-finite samples and validates params', () => {
    const est = new StartupGyroBias({ windowS: 0.1 });
    for (let i = 0; i < 30; i++) est.update(i % 3 === 0 ? [NaN, 0, 0] : BIAS, [0, 0, 9.81], 0.005);
    expect(est.getBias()).toEqual(BIAS);
    expect(() => new StartupGyroBias({ gyroStdMax: 0 })).toThrowError(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION', details: { option: 'gyroStdMax' } }));
  });
});
