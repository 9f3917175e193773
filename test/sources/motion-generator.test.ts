import { describe, it, expect } from 'vitest';
import { MotionGenerator } from '../../server/src/sources/motion-generator.js';
import { quatAngleBetween, quatIntegrateGyro, quatRotate, quatRotateInverse, type Quat } from '../../server/src/math/quat.js';
import { vec3Norm, type Vec3 } from '../../server/src/math/vec3.js';

describe('MotionGenerator', () => {
  it('has a body rate that integrates to its orientation (the rate is the derivative of q)', () => {
    const m = new MotionGenerator();
    const dt = 1e-3;
    const q: Quat = [...m.truthAt(0).q] as Quat;
    for (let t = 0; t < 16 - 1e-9; t += dt) {
      // midpoint rate: second-order accurate
      quatIntegrateGyro(q, m.truthAt(t + dt / 2).omega, dt, q);
    }
    expect(quatAngleBetween(q, m.truthAt(16).q)).toBeLessThan(1e-5);
  });

  it('rests perfectly still at the end of each cycle, and moves smoothly into and out of rest', () => {
    const m = new MotionGenerator({ cycleS: 8, restS: 2, rampS: 0.5 });
    const a = m.truthAt(6.2);
    const b = m.truthAt(7.9);
    expect(a.rest).toBe(true);
    expect(vec3Norm(a.omega)).toBe(0);
    expect(quatAngleBetween(a.q, b.q)).toBeLessThan(1e-12);
    expect(m.truthAt(3).rest).toBe(false);
    expect(vec3Norm(m.truthAt(3).omega)).toBeGreaterThan(0.05);
    // No jump in rate at the ramp edges.
    for (const edge of [0.5, 5.5, 6, 8, 8.5]) {
      const before = m.truthAt(edge - 1e-6).omega;
      const after = m.truthAt(edge + 1e-6).omega;
      expect(vec3Norm([before[0] - after[0], before[1] - after[1], before[2] - after[2]])).toBeLessThan(1e-4);
    }
  });

  it('looks like a head: yaw sweeps tens of degrees, rates below 200 °/s, gravity stays mostly up', () => {
    const m = new MotionGenerator();
    let maxRate = 0;
    let maxTilt = 0;
    for (let t = 0; t < 32; t += 0.01) {
      const tr = m.truthAt(t);
      maxRate = Math.max(maxRate, vec3Norm(tr.omega));
      const up = quatRotate(tr.q, [0, 0, 1]);
      maxTilt = Math.max(maxTilt, Math.acos(Math.min(1, up[2])));
    }
    expect(maxRate).toBeGreaterThan(0.5);
    expect(maxRate).toBeLessThan((200 * Math.PI) / 180);
    expect(maxTilt).toBeLessThan(Math.PI / 3);
  });

  it('gives the lever-arm acceleration of a point turning about the neck', () => {
    const r: Vec3 = [0, 0.05, 0.12];
    const m = new MotionGenerator({ leverArm: r });
    const pos = (t: number): Vec3 => quatRotate(m.truthAt(t).q, r);
    const h = 1e-3;
    for (const t of [1.3, 2.7, 4.1]) {
      const p0 = pos(t - h);
      const p1 = pos(t);
      const p2 = pos(t + h);
      const accEarth: Vec3 = [0, 1, 2].map((k) => (p2[k] - 2 * p1[k] + p0[k]) / (h * h)) as Vec3;
      const expected = quatRotateInverse(m.truthAt(t).q, accEarth);
      const got = m.truthAt(t).linAcc;
      expect(vec3Norm(expected)).toBeGreaterThan(0.01);
      for (let k = 0; k < 3; k++) expect(got[k]).toBeCloseTo(expected[k], 3);
    }
    expect(vec3Norm(m.truthAt(7).linAcc)).toBe(0);
  });

  it('rejects a rest period that leaves no room for the ramps', () => {
    expect(() => new MotionGenerator({ cycleS: 2, restS: 1.5, rampS: 0.5 })).toThrow(/restS/);
  });
});
