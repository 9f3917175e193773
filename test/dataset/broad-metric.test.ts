import { describe, it, expect } from 'vitest';
import { scoreQuats, meanScore } from '../../server/src/dataset/broad-metric.js';
import { quatFromAxisAngle, quatMultiply, quatFromEulerZYX, type Quat } from '../../server/src/math/quat.js';

const D = Math.PI / 180;

/** n reference orientations spread over the sphere and estimates err ⊗ ref. */
function pair(n: number, err: (i: number) => Quat): { est: Float64Array; ref: Float64Array; mask: Uint8Array } {
  const est = new Float64Array(4 * n);
  const ref = new Float64Array(4 * n);
  for (let i = 0; i < n; i++) {
    const r = quatFromEulerZYX(i * 0.7, Math.sin(i) * 1.2, i * 0.3);
    const e = quatMultiply(err(i), r);
    ref.set(r, 4 * i);
    est.set(i % 2 ? e.map((v) => -v) : e, 4 * i); // sign must not matter
  }
  return { est, ref, mask: new Uint8Array(n).fill(1) };
}

describe('scoreQuats', () => {
  it('pure heading error of 10°: heading 10, inclination 0, total 10', () => {
    const { est, ref, mask } = pair(50, () => quatFromAxisAngle([0, 0, 1], 10 * D));
    const s = scoreQuats(est, ref, mask, { sixD: false });
    expect(s.heading_deg).toBeCloseTo(10, 9);
    expect(s.inclination_deg).toBeCloseTo(0, 6);
    expect(s.total_deg).toBeCloseTo(10, 9);
    expect(s.n).toBe(50);
    expect(s.headingOffset_deg).toBe(0);
  });

  it('pure tilt error of 5°: inclination 5, heading 0', () => {
    const { est, ref, mask } = pair(40, (i) => quatFromAxisAngle([Math.cos(i), Math.sin(i), 0], 5 * D));
    const s = scoreQuats(est, ref, mask, { sixD: false });
    expect(s.inclination_deg).toBeCloseTo(5, 9);
    expect(s.heading_deg).toBeCloseTo(0, 6);
    expect(s.total_deg).toBeCloseTo(5, 9);
  });

  it('RMS over rows: errors 3° and 4° give √12.5°', () => {
    const { est, ref, mask } = pair(2, (i) => quatFromAxisAngle([1, 0, 0], (i ? 4 : 3) * D));
    expect(scoreQuats(est, ref, mask, { sixD: false }).total_deg).toBeCloseTo(Math.sqrt(12.5), 9);
  });

  it('6D removes one constant heading offset, leaving the varying part', () => {
    const { est, ref, mask } = pair(100, (i) => quatMultiply(
      quatFromAxisAngle([0, 0, 1], (170 + (i % 2 ? 2 : -2)) * D),
      quatFromAxisAngle([1, 0, 0], 3 * D),
    ));
    const s9 = scoreQuats(est, ref, mask, { sixD: false });
    const s6 = scoreQuats(est, ref, mask, { sixD: true });
    expect(s9.heading_deg).toBeGreaterThan(160);
    expect(s6.headingOffset_deg).toBeCloseTo(170, 6);
    expect(s6.heading_deg).toBeCloseTo(2, 6);
    expect(s6.inclination_deg).toBeCloseTo(3, 6);
    expect(s6.inclination_deg).toBeCloseTo(s9.inclination_deg, 9);
  });

  it('skips unscored rows and missing references; no NaN at the edges', () => {
    const { est, ref, mask } = pair(4, () => quatFromAxisAngle([0, 1, 0], 20 * D));
    ref.fill(NaN, 0, 4);
    mask[1] = 0;
    est.set([1, 0, 0, 0], 8);
    ref.set([1 + 1e-12, 0, 0, 0], 8); // rounding overshoot must not give NaN
    const s = scoreQuats(est, ref, mask, { sixD: true });
    expect(s.n).toBe(2);
    expect(s.total_deg).toBeCloseTo(Math.sqrt(200), 6);
    expect(scoreQuats(est, ref, new Uint8Array(4), { sixD: false }).n).toBe(0);
  });
});

describe('meanScore', () => {
  it('averages per-trial RMSEs and sums n', () => {
    const a = { total_deg: 1, heading_deg: 2, inclination_deg: 3, n: 10, headingOffset_deg: 0 };
    const b = { total_deg: 3, heading_deg: 4, inclination_deg: 5, n: 30, headingOffset_deg: 0 };
    expect(meanScore([a, b])).toEqual({ total_deg: 2, heading_deg: 3, inclination_deg: 4, n: 40, headingOffset_deg: 0 });
  });
});
