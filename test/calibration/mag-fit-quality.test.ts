import { describe, it, expect } from 'vitest';
import { assessMagPoints, describeFailures, DEFAULT_MAG_FIT_CRITERIA, type MagModel } from '../../server/src/calibration/mag-fit-quality.js';
import { fitEllipsoid } from '../../server/src/calibration/ellipsoid-fit.js';
import { SPHERE_REGIONS } from '../../server/src/calibration/sphere-regions.js';

const IDENTITY: MagModel = { offset: [0, 0, 0], softIron: [[1, 0, 0], [0, 1, 0], [0, 0, 1]] };
const OFFSET = [23.5, -41.2, 12.8];

/** n directions of a Fibonacci (golden-angle) spiral: evenly spread over the whole sphere, in closed form. */
function fibonacci(n: number): number[][] {
  const out: number[][] = [];
  for (let i = 0; i < n; i++) {
    const z = 1 - (2 * (i + 0.5)) / n;
    const s = Math.sqrt(1 - z * z);
    const lon = i * Math.PI * (3 - Math.sqrt(5));
    out.push([s * Math.cos(lon), s * Math.sin(lon), z]);
  }
  return out;
}

/** Raw readings offset + diag(axes)·u for each direction u, plus a deterministic ±`jitter` µT wiggle. */
function ellipsoid(dirs: number[][], axes: number[], jitter = 0): Float64Array {
  const out = new Float64Array(3 * dirs.length);
  dirs.forEach((u, i) => {
    const wiggle = [Math.sin(1.3 * i), Math.cos(2.1 * i), Math.sin(0.7 * i + 1)];
    for (let a = 0; a < 3; a++) out[3 * i + a] = OFFSET[a] + axes[a] * u[a] + jitter * wiggle[a];
  });
  return out;
}

describe('assessMagPoints', () => {
  it('passes a full sphere of Earth-like field with every figure small, measured around the fit', () => {
    const a = assessMagPoints(ellipsoid(fibonacci(1500), [48, 46, 50], 0.3), IDENTITY);
    expect(a.quality.failed).toEqual([]);
    expect(a.quality.centre).toBe('fit');
    expect(a.quality.gapsPct).toBeLessThan(1);
    expect(a.quality.variancePct).toBeLessThan(1.5);
    expect(a.quality.wobblePct).toBeLessThan(1);
    expect(a.quality.fitErrorPct).toBeLessThan(1.5);
    expect(a.quality.fieldUt).toBeCloseTo(Math.cbrt(48 * 46 * 50), 0);
    for (let i = 0; i < 3; i++) expect(a.model.offset[i]).toBeCloseTo(OFFSET[i], 0);
    expect(a.quality.regions).toHaveLength(SPHERE_REGIONS);
    expect(a.quality.regions.reduce((s, c) => s + c, 0)).toBe(1500);
  });

  it('fails a 2 s rest on gaps (~99 %) and field: its noise fits a tiny sphere it surrounds, but it is seen from the previous centre', () => {
    const rest = ellipsoid(Array.from({ length: 200 }, () => [0.6, 0.0, 0.8]), [48, 48, 48], 0.3);
    // The trap: around the noise fit's own centre the cloud reaches most regions.
    const own = fitEllipsoid(rest);
    expect(own.fieldStrength).toBeLessThan(5);
    const a = assessMagPoints(rest, IDENTITY);
    expect(a.quality.centre).toBe('previous');
    expect(a.quality.gapsPct).toBeGreaterThan(98);
    expect(a.quality.gapsPct).toBeLessThan(100);
    expect(a.quality.failed).toEqual(expect.arrayContaining(['gaps', 'field']));
    expect(describeFailures(a.quality)).toMatch(/gaps 99\.0 % \(need < 15 %\).*field \d\.\d µT \(need 22–67 µT\)/);
  });

  it('fails a half sphere on gaps only', () => {
    const upper = fibonacci(3000).filter((u) => u[2] > 0);
    const a = assessMagPoints(ellipsoid(upper, [48, 48, 48]), IDENTITY);
    expect(a.quality.centre).toBe('fit');
    expect(a.quality.gapsPct).toBeGreaterThan(45);
    expect(a.quality.gapsPct).toBeLessThan(55);
    expect(a.quality.failed).toContain('gaps');
    expect(a.quality.failed).not.toContain('field');
  });

  it('fails a full sphere of 1.5 µT on the field', () => {
    const a = assessMagPoints(ellipsoid(fibonacci(1500), [1.5, 1.5, 1.5]), IDENTITY);
    expect(a.quality.fieldUt).toBeCloseTo(1.5, 6);
    expect(a.quality.failed).toContain('field');
    expect(describeFailures(a.quality)).toContain('field 1.5 µT (need 22–67 µT)');
  });

  it('fails an ellipsoid squashed 2:1 on the soft-iron limit, though its fit is exact', () => {
    const a = assessMagPoints(ellipsoid(fibonacci(1500), [50, 50, 25]), IDENTITY);
    expect(a.fit!.axisRatio).toBeCloseTo(2, 6);
    expect(a.quality.fitErrorPct).toBeLessThan(1e-6);
    expect(a.quality.failed).toContain('softIron');
    expect(describeFailures(a.quality)).toContain(`soft iron axis ratio 2.00 (need ≤ ${DEFAULT_MAG_FIT_CRITERIA.maxAxisRatio})`);
  });

  it('fails noisy points on variance and fit error, and an off-centre cloud on wobble', () => {
    const noisy = assessMagPoints(ellipsoid(fibonacci(1500), [48, 48, 48], 6), IDENTITY);
    expect(noisy.quality.failed).toEqual(expect.arrayContaining(['variance', 'fitError']));
    // Measured around a centre 10 µT off (the fit is refused here, so the previous centre is used): wobble ≈ 0.7 × offset / field.
    const shifted: MagModel = { offset: [OFFSET[0] + 10, OFFSET[1], OFFSET[2]], softIron: IDENTITY.softIron };
    const wob = assessMagPoints(ellipsoid(fibonacci(1500), [48, 48, 48]), shifted, { ...DEFAULT_MAG_FIT_CRITERIA, maxAxisRatio: 0.5 });
    expect(wob.quality.centre).toBe('previous');
    expect(wob.quality.wobblePct).toBeGreaterThan(6);
    expect(wob.quality.gapsPct).toBeLessThan(1);
    expect(wob.quality.failed).toContain('wobble');
  });

  it('reports too few points as no fit: fit error and field fail', () => {
    const a = assessMagPoints(ellipsoid(fibonacci(10), [48, 48, 48]), IDENTITY);
    expect(a.fit).toBeNull();
    expect(a.fitProblem).toMatch(/fewer than/);
    expect(a.quality.failed).toEqual(expect.arrayContaining(['fitError', 'field']));
    expect(describeFailures(a.quality)).toContain('field: no fit');
  });
});
