import { describe, expect, it } from 'vitest';
import { wrapAngle } from '../../server/src/math/angle.js';

describe('wrapAngle', () => {
  it('keeps angles in (−π, π] and maps others by whole turns', () => {
    expect(wrapAngle(0.5)).toBe(0.5);
    expect(wrapAngle(Math.PI)).toBe(Math.PI);
    expect(wrapAngle(-Math.PI)).toBe(Math.PI);
    expect(wrapAngle(Math.PI + 0.25)).toBeCloseTo(-Math.PI + 0.25, 12);
    expect(wrapAngle(-Math.PI - 0.25)).toBeCloseTo(Math.PI - 0.25, 12);
    expect(wrapAngle(7 * Math.PI + 0.1)).toBeCloseTo(-Math.PI + 0.1, 9);
    expect(wrapAngle(-20 * Math.PI - 0.3)).toBeCloseTo(-0.3, 9);
  });
});
