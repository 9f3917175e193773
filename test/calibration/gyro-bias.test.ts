import { describe, it, expect } from 'vitest';
import { MAX_PLAUSIBLE_GYRO_BIAS, StartupGyroBias } from '../../server/src/calibration/gyro-bias.js';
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

  describe('plausibility (issue 10: a constant reading is not always a bias)', () => {
    const DEG = Math.PI / 180;
    /** Runs `n` samples at 100 Hz with the gyro `gyr`, a magnetometer turning at `yawRate` rad/s about z (every sample), and returns the statuses seen. */
    function run(est: StartupGyroBias, gyr: Vec3, yawRate: number, n = 150, clipped = false): Set<string> {
      const seen = new Set<string>();
      for (let i = 0; i < n; i++) {
        const a = yawRate * i * 0.01;
        const mag: Vec3 = [20 * Math.cos(a) + noise(i, 0.4), 20 * Math.sin(a) + noise(i + 3, 0.4), -45 + noise(i + 7, 0.4)];
        seen.add(est.update([gyr[0] + noise(i, 0.002), gyr[1], gyr[2]], [noise(i, 0.02), 0, 9.81], 0.01, mag, clipped));
      }
      return seen;
    }

    it('takes a plausible bias (3 °/s) while the magnetometer stays put', () => {
      const est = new StartupGyroBias({ windowS: 1 });
      run(est, [0, 0, 3 * DEG], 0);
      expect(est.getStatus()).toBe('done');
      expect(est.getBias()![2]).toBeCloseTo(3 * DEG, 6);
    });

    it('refuses a steady yaw rotation of 5 °/s (below the bound) because the magnetometer turned', () => {
      const est = new StartupGyroBias({ windowS: 1 });
      const seen = run(est, [0, 0, 5 * DEG], 5 * DEG);
      expect(seen.has('refused')).toBe(true);
      expect(est.getBias()).toBeNull();
      expect(est.getRefusal()).toMatchObject({ reason: 'rotating' });
      expect(est.getRefusal()!.rate[2]).toBeCloseTo(5 * DEG, 3);
    });

    it('refuses a mean rate beyond the MPU-9250 bound (17 °/s per axis), also without a magnetometer', () => {
      expect(MAX_PLAUSIBLE_GYRO_BIAS).toBeCloseTo(17 * DEG, 12);
      const est = new StartupGyroBias({ windowS: 0.5 });
      for (let i = 0; i < 80; i++) est.update([0, -18 * DEG, 0], [0, 0, 9.81], 0.01);
      expect(est.getStatus()).toBe('refused');
      expect(est.getRefusal()).toMatchObject({ reason: 'beyond' });
      expect(est.getRefusal()!.message).toMatch(/-18\.00.*±17 °\/s/);
      // 16.9 °/s is still a bias.
      est.reset();
      for (let i = 0; i < 80; i++) est.update([0, -16.9 * DEG, 0], [0, 0, 9.81], 0.01);
      expect(est.getStatus()).toBe('done');
    });

    it('refuses a window in which a gyro axis was clipped (a saturated axis reads constant)', () => {
      const est = new StartupGyroBias({ windowS: 1 });
      run(est, [0, 0, 0.01], 0, 150, true);
      expect(est.getRefusal()).toMatchObject({ reason: 'clipped' });
      expect(est.getBias()).toBeNull();
    });

    it('collects again after a refusal: the device put down still gives its bias', () => {
      const est = new StartupGyroBias({ windowS: 1 });
      run(est, [0, 0, 5 * DEG], 5 * DEG);
      expect(est.getRefusal()).not.toBeNull();
      run(est, [0.01, 0, 0], 0, 250);
      expect(est.getStatus()).toBe('done');
      expect(est.getBias()![0]).toBeCloseTo(0.01, 3);
    });
  });
});
