import { describe, it, expect } from 'vitest';
import { MagDisturbanceDetector } from '../../server/src/fusion/mag-disturbance.js';
import type { Vec3 } from '../../server/src/math/vec3.js';

const DEG = Math.PI / 180;
const CFG = {
  currentTau: 0.05, refTau: 20, normTh: 0.1, dipTh: 10 * DEG, newTime: 20, newFirstTime: 5, newMinGyr: 20 * DEG,
  minUndisturbedTime: 0.5, maxRejectionTime: 60, rejectionFactor: 2, muteFromStart: true, firstFieldWithoutRotation: true,
  graded: false, trustFullBelow: 0.5, trustMuteAbove: 2, trustHeadingSigma: 0, trustHeadingTau: 1, trustRecoveryTime: 1, unverifiedGain: 0.5, unverifiedMuteAbove: 4,
};
const dt = 0.01;

function feed(d: MagDisturbanceDetector, seconds: number, field: Vec3, rate = 0): number {
  let k = 0;
  for (let i = 0; i < seconds / dt; i++) {
    d.update(field, [rate, 0, 0]);
    k = d.gain;
  }
  return k;
}

describe('MagDisturbanceDetector', () => {
  it('learns the first field after newFirstTime, then trusts it', () => {
    const d = new MagDisturbanceDetector(CFG, dt);
    expect(feed(d, 4, [0, 20, -40])).toBe(0);
    expect(d.disturbed).toBe(true);
    expect(feed(d, 2, [0, 20, -40])).toBe(1);
    expect(d.disturbed).toBe(false);
    expect(d.reference.norm).toBeCloseTo(Math.hypot(20, 40), 6);
  });

  it('matchesReference: a field within the norm and dip tolerances of the reference, none without one', () => {
    const d = new MagDisturbanceDetector(CFG, dt);
    const n = Math.hypot(20, 40), dip = Math.atan2(40, 20);
    expect(d.matchesReference(n, dip)).toBe(false);
    feed(d, 6, [0, 20, -40]);
    expect(d.matchesReference(n, dip)).toBe(true);
    expect(d.matchesReference(1.09 * n, dip)).toBe(true);
    expect(d.matchesReference(1.11 * n, dip)).toBe(false);
    expect(d.matchesReference(n, dip + 9 * DEG)).toBe(true);
    expect(d.matchesReference(n, dip - 11 * DEG)).toBe(false);
  });

  it('flags a norm or dip change, mutes for maxRejectionTime, then halves the gain', () => {
    const d = new MagDisturbanceDetector(CFG, dt);
    feed(d, 10, [0, 20, -40]);
    expect(feed(d, 1, [0, 30, -60])).toBe(0); // norm +50 %
    expect(d.disturbed).toBe(true);
    feed(d, 2, [0, 20, -40]);
    expect(d.disturbed).toBe(false);
    expect(feed(d, 1, [0, 44.7, 0])).toBe(0); // same norm, dip 63° → 0°
    expect(feed(d, 70, [0, 44.7, 0])).toBe(0.5); // still, so never accepted as new
  });

  it('accepts a steady new field after newTime of rotation', () => {
    const d = new MagDisturbanceDetector(CFG, dt);
    feed(d, 10, [0, 20, -40]);
    feed(d, 19, [0, 30, -60], 1);
    expect(d.disturbed).toBe(true);
    feed(d, 2, [0, 30, -60], 1);
    expect(d.disturbed).toBe(false);
    // The candidate follows the new field with refTau, so the accepted norm is within a few per cent.
    expect(Math.abs(d.reference.norm / Math.hypot(30, 60) - 1)).toBeLessThan(0.03);
  });
});
