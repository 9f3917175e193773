import { describe, it, expect } from 'vitest';
import { regionCentre, sphereRegion, SPHERE_BANDS, SPHERE_REGIONS } from '../../server/src/calibration/sphere-regions.js';

describe('sphere regions', () => {
  it('has 100 regions in bands of 1, 15, 34, 34, 15, 1 with MotionCal\'s boundaries (78.52°, 42.84°, equator)', () => {
    expect(SPHERE_REGIONS).toBe(100);
    expect([...SPHERE_BANDS]).toEqual([1, 15, 34, 34, 15, 1]);
    const at = (latDeg: number, lonDeg: number): number => {
      const la = (latDeg * Math.PI) / 180, lo = (lonDeg * Math.PI) / 180;
      return sphereRegion(Math.cos(la) * Math.cos(lo), Math.cos(la) * Math.sin(lo), Math.sin(la));
    };
    expect(at(90, 0)).toBe(0);
    expect(at(78.6, 10)).toBe(0);
    expect(at(78.4, 10)).toBe(1);
    expect(at(42.9, 359)).toBe(15);
    expect(at(42.8, 1)).toBe(16);
    expect(at(0.1, 359.9)).toBe(49);
    expect(at(-0.1, 0.1)).toBe(50);
    expect(at(-42.9, 0.1)).toBe(84);
    expect(at(-78.6, 0)).toBe(99);
  });

  it('cuts the sphere into equal areas: a uniform grid in (z, longitude) fills every region equally', () => {
    // z uniform and longitude uniform is the uniform distribution on the sphere (Archimedes).
    const counts = new Array<number>(SPHERE_REGIONS).fill(0);
    const nz = 500, nl = 1020; // z steps and longitude steps that fit every band's boundaries
    for (let i = 0; i < nz; i++) {
      const z = 1 - (2 * (i + 0.5)) / nz;
      const s = Math.sqrt(1 - z * z);
      for (let j = 0; j < nl; j++) {
        const lon = (2 * Math.PI * (j + 0.5)) / nl;
        counts[sphereRegion(s * Math.cos(lon), s * Math.sin(lon), z)]++;
      }
    }
    const each = (nz * nl) / SPHERE_REGIONS;
    for (const c of counts) expect(Math.abs(c - each) / each).toBeLessThan(1e-9);
  });

  it("puts each region's centre inside that region", () => {
    for (let k = 0; k < SPHERE_REGIONS; k++) {
      const u = regionCentre(k);
      expect(Math.hypot(...u)).toBeCloseTo(1, 12);
      expect(sphereRegion(...u)).toBe(k);
    }
    expect(() => regionCentre(100)).toThrow(RangeError);
  });
});
