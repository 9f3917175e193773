import { describe, it, expect } from 'vitest';
import fc from 'fast-check';
import { predictThree } from '../../web/js/pose-predict.js';
import { enuQuatToThree } from '../../web/js/frame-mapping.js';
import { predictOrientation } from '../../server/src/fusion/predictor.js';
import { quatNormalize, type Quat } from '../../server/src/math/quat.js';
import type { Vec3 } from '../../server/src/math/vec3.js';

function expectSameRotation(a: number[], b: number[], digits = 9): void {
  const dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
  expect(Math.abs(dot)).toBeCloseTo(1, digits);
}

describe('page-side prediction equals the server predictor (constant rate)', () => {
  it('matches predictOrientation mapped to three.js for random poses, rates and horizons', () => {
    const finite = fc.double({ min: -1, max: 1, noNaN: true });
    fc.assert(
      fc.property(fc.tuple(finite, finite, finite, finite), fc.tuple(fc.double({ min: -12, max: 12, noNaN: true }), fc.double({ min: -12, max: 12, noNaN: true }), fc.double({ min: -12, max: 12, noNaN: true })), fc.double({ min: 0, max: 0.1, noNaN: true }), (qq, rate, h) => {
        fc.pre(Math.hypot(...qq) > 0.1);
        const q = quatNormalize([...qq] as Quat);
        const server = predictOrientation(q, rate as Vec3, h);
        expectSameRotation(predictThree(q, rate, h), enuQuatToThree(server));
      }),
    );
  });

  it('a yaw rate of 90°/s over 100 ms turns 9° about Up (three.js +y)', () => {
    const p = predictThree([1, 0, 0, 0], [0, 0, Math.PI / 2], 0.1);
    const half = (9 * Math.PI) / 180 / 2;
    expectSameRotation(p, [0, Math.sin(half), 0, Math.cos(half)], 12);
  });

  it('no rate, zero or bad horizon: the unpredicted orientation', () => {
    const q: Quat = quatNormalize([0.9, 0.1, -0.3, 0.2]);
    for (const [rate, h] of [[null, 0.02], [[1, 2, 3], 0], [[1, 2, 3], Number.NaN], [[Number.NaN, 0, 0], 0.02]] as const) {
      expectSameRotation(predictThree(q, rate as ArrayLike<number> | null, h), enuQuatToThree(q), 12);
    }
  });
});
