import { describe, it, expect } from 'vitest';
import { fitAccelSixPosition, STANDARD_GRAVITY } from '../../server/src/calibration/accel-six-position.js';
import type { Vec3 } from '../../server/src/math/vec3.js';

const OFFSET: Vec3 = [0.25, -0.4, 0.6];
const SCALE: Vec3 = [1.02, 0.97, 1.05];
const UPS: Vec3[] = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]];

/** Raw reading of a sensor with OFFSET/SCALE at rest with `up` up, slightly misaligned (`tilt` rad). */
function raw(up: Vec3, tilt = 0): Vec3 {
  const u: Vec3 = [up[0] + tilt * up[1], up[1] + tilt * up[2], up[2] + tilt * up[0]];
  const n = Math.hypot(...u);
  return [0, 1, 2].map((i) => (u[i] / n) * STANDARD_GRAVITY * SCALE[i] + OFFSET[i]) as Vec3;
}

describe('fitAccelSixPosition', () => {
  it('recovers a known offset and per-axis scale from six means (any order) within 1 %', () => {
    const fit = fitAccelSixPosition([...UPS].reverse().map((u) => raw(u, 0.02)));
    for (let i = 0; i < 3; i++) {
      expect(Math.abs(fit.offset[i] - OFFSET[i])).toBeLessThan(0.01 * STANDARD_GRAVITY * 0.1);
      expect(Math.abs(fit.scale[i] - SCALE[i]) / SCALE[i]).toBeLessThan(0.01);
    }
    expect(fit.residualRms).toBeLessThan(0.05);
  });

  it('is exact for perfect alignment, also from windows of noisy samples', () => {
    const windows = UPS.map((u) => {
      const m = raw(u);
      const w = new Float64Array(300);
      for (let j = 0; j < 100; j++) for (let i = 0; i < 3; i++) w[3 * j + i] = m[i] + (j % 2 === 0 ? 0.05 : -0.05);
      return w;
    });
    const fit = fitAccelSixPosition(windows);
    for (let i = 0; i < 3; i++) {
      expect(fit.offset[i]).toBeCloseTo(OFFSET[i], 12);
      expect(fit.scale[i]).toBeCloseTo(SCALE[i], 12);
    }
    expect(fit.residualRms).toBeLessThan(1e-12);
  });

  it('throws IMU_ERR_CALIBRATION naming a missing position', () => {
    const five = UPS.slice(0, 5).map((u) => raw(u));
    expect(() => fitAccelSixPosition(five)).toThrowError(expect.objectContaining({ code: 'IMU_ERR_CALIBRATION', message: expect.stringContaining('-z') }));
    expect(() => fitAccelSixPosition([...five, [NaN, 0, 0]])).toThrowError(expect.objectContaining({ code: 'IMU_ERR_CALIBRATION' }));
    expect(() => fitAccelSixPosition(UPS.map((u) => raw(u)), 0)).toThrowError(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION' }));
  });
});
