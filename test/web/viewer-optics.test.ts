import { describe, it, expect } from 'vitest';
import {
  DEFAULT_VIEWER_PARAMS,
  VIEWER_PARAM_RANGES,
  checkViewerParams,
  distortionFactor,
  eyeExtentsMm,
  eyeFrustum,
  lensCenterUv,
  viewerOptics,
} from '../../web/js/viewer-optics.js';

const P = { ...DEFAULT_VIEWER_PARAMS };

describe('viewer optics (course viewer: f 40 mm, lens–screen 39 mm, 132.5 × 74.5 mm screen, IPD 64 mm)', () => {
  it('thin-lens magnification and virtual image distance', () => {
    const o = viewerOptics(P);
    // M = f / (f − d) = 40 / 1; d′ = d f / (f − d) = 1560 mm; eye to image d′ + 18 mm eye relief.
    expect(o.magnification).toBeCloseTo(40, 12);
    expect(o.imageDistanceMm).toBeCloseTo(1560, 9);
    expect(o.eyeToImageMm).toBeCloseTo(1578, 9);
  });

  it('field of view per eye from the magnified half screen: about 80° × 86.7°', () => {
    const o = viewerOptics(P);
    const deg = (x: number): number => (Math.atan((40 * x) / 1578) * 180) / Math.PI;
    // Vertical: ±37.25 mm; horizontal: 32 mm inwards (ipd/2), 34.25 mm outwards (66.25 − 32).
    expect(o.fovVerticalDeg).toBeCloseTo(2 * deg(37.25), 9);
    expect(o.fovHorizontalDeg).toBeCloseTo(deg(32) + deg(34.25), 9);
    expect(o.fovVerticalDeg).toBeCloseTo(86.7, 1);
    expect(o.fovHorizontalDeg).toBeCloseTo(80.0, 1);
  });

  it('each eye sees its half of the screen, mirrored, around its lens axis', () => {
    const l = eyeExtentsMm(P, -1);
    const r = eyeExtentsMm(P, 1);
    expect(l.right - l.left).toBeCloseTo(P.screenWidthMm / 2, 12);
    expect(l).toEqual({ left: -r.right, right: -r.left, top: r.top, bottom: r.bottom });
    expect(l.right).toBe(P.ipdMm / 2);
  });

  it('the off-axis frustum is the half screen scaled by M·near/(eye to image)', () => {
    const near = 0.05;
    const f = eyeFrustum(P, 1, near);
    const e = eyeExtentsMm(P, 1);
    const s = (near * 40) / 1578;
    expect(f.left).toBeCloseTo(e.left * s, 12);
    expect(f.right).toBeCloseTo(e.right * s, 12);
    expect(f.top).toBeCloseTo(37.25 * s, 12);
    // tan of the half angles match the field of view.
    expect(((Math.atan(f.top / near) * 2 * 180) / Math.PI)).toBeCloseTo(viewerOptics(P).fovVerticalDeg, 9);
  });

  it('lens centres in texture coordinates: 1 − ipd/W (left) and ipd/W (right), as the course computes them', () => {
    expect(lensCenterUv(P, -1)[0]).toBeCloseTo(1 - 64 / 132.5, 12);
    expect(lensCenterUv(P, 1)[0]).toBeCloseTo(64 / 132.5, 12);
    expect(lensCenterUv(P, 1)[1]).toBe(0.5);
  });

  it('distortion factor 1 + K1 r² + K2 r⁴', () => {
    expect(distortionFactor(0.34, 0.55, 0)).toBe(1);
    expect(distortionFactor(0.34, 0.55, 0.5)).toBeCloseTo(1 + 0.34 * 0.25 + 0.55 * 0.0625, 12);
  });

  it('checkViewerParams names the bad parameter; defaults are valid and inside their ranges', () => {
    expect(checkViewerParams({ ...P })).toEqual(P);
    for (const [k, r] of Object.entries(VIEWER_PARAM_RANGES)) {
      const v = (P as Record<string, number>)[k];
      expect(v).toBeGreaterThanOrEqual(r.min);
      expect(v).toBeLessThanOrEqual(r.max);
    }
    expect(() => checkViewerParams({ ...P, ipdMm: 200 })).toThrow(/'ipdMm'/);
    expect(() => checkViewerParams({ ...P, k1: Number.NaN })).toThrow(/'k1'/);
    expect(() => checkViewerParams({ ...P, lensScreenMm: 45 })).toThrow(/'lensScreenMm'.*inside the focal length/);
  });
});
