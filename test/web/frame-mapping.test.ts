import { describe, it, expect } from 'vitest';
import fc from 'fast-check';
import {
  enuQuatToThree,
  enuVecToThree,
  sensorVecToModel,
  recenterYawOffset,
  eulerZyxDeg,
  MODEL_AXES,
} from '../../web/js/frame-mapping.js';
import { multiplyXyzw, rotateVec } from '../helpers/three-math.js';
import { quatFromAxisAngle, quatRotate, quatToEulerZYX, quatNormalize, type Quat } from '../../server/src/math/quat.js';
import type { Vec3 } from '../../server/src/math/vec3.js';

const D90 = Math.PI / 2;

function cross(a: ArrayLike<number>, b: ArrayLike<number>): number[] {
  return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
}

function expectVec(actual: ArrayLike<number>, expected: ArrayLike<number>, digits = 9): void {
  for (let i = 0; i < 3; i++) expect(actual[i]).toBeCloseTo(expected[i], digits);
}

/** Where a model-local axis points in the three.js world for server quaternion q. */
function worldAxis(q: Quat, local: readonly number[]): number[] {
  return rotateVec(enuQuatToThree(q), local);
}

describe('frame-mapping: ENU (server) to three.js (E, Up, −N)', () => {
  it('the world axis change keeps ENU right-handed: image(E) × image(N) = image(Up)', () => {
    const e = enuVecToThree([1, 0, 0]);
    const n = enuVecToThree([0, 1, 0]);
    const u = enuVecToThree([0, 0, 1]);
    expectVec(e, [1, 0, 0]);
    expectVec(u, [0, 1, 0]);
    expectVec(n, [0, 0, -1]);
    // ENU is right-handed (E × N = U); the image must be too.
    expectVec(cross(e, n), u);
  });

  it('the model axes are the sensor axes through the same change and stay right-handed', () => {
    expectVec(sensorVecToModel([1, 0, 0]), MODEL_AXES.nose);
    expectVec(sensorVecToModel([0, 1, 0]), MODEL_AXES.leftEar);
    expectVec(sensorVecToModel([0, 0, 1]), MODEL_AXES.top);
    expectVec(cross(MODEL_AXES.nose, MODEL_AXES.leftEar), MODEL_AXES.top);
  });

  it('identity: upright head, nose East (+x), left ear North (−z), top Up (+y)', () => {
    const q: Quat = [1, 0, 0, 0];
    expectVec(worldAxis(q, MODEL_AXES.nose), [1, 0, 0]);
    expectVec(worldAxis(q, MODEL_AXES.leftEar), [0, 0, -1]);
    expectVec(worldAxis(q, MODEL_AXES.top), [0, 1, 0]);
  });

  it('+90° about sensor z (yaw left): nose East → North, i.e. +x → −z in three', () => {
    const q = quatFromAxisAngle([0, 0, 1], D90);
    expectVec(worldAxis(q, MODEL_AXES.nose), [0, 0, -1]);
    expectVec(worldAxis(q, MODEL_AXES.top), [0, 1, 0]);
    // Left ear swings from North to West.
    expectVec(worldAxis(q, MODEL_AXES.leftEar), [-1, 0, 0]);
  });

  it('+90° about sensor y (pitch): nose goes down', () => {
    const q = quatFromAxisAngle([0, 1, 0], D90);
    // Right-hand rule about y: R_y(90°) x = y × x = −z, i.e. down in ENU.
    expectVec(quatRotate(q, [1, 0, 0]), [0, 0, -1]);
    expectVec(worldAxis(q, MODEL_AXES.nose), [0, -1, 0]);
    expectVec(worldAxis(q, MODEL_AXES.leftEar), [0, 0, -1]);
  });

  it('+90° about sensor x (roll): left ear goes up, top of head tilts to the right (South)', () => {
    const q = quatFromAxisAngle([1, 0, 0], D90);
    expectVec(worldAxis(q, MODEL_AXES.leftEar), [0, 1, 0]);
    expectVec(worldAxis(q, MODEL_AXES.nose), [1, 0, 0]);
    // R_x(90°) z = x × z = −y (South), which is +z in three.
    expectVec(worldAxis(q, MODEL_AXES.top), [0, 0, 1]);
  });

  it('for any rotation, the model shows exactly what the server math says (any sensor vector)', () => {
    const comp = fc.double({ min: -1, max: 1, noNaN: true });
    fc.assert(
      fc.property(fc.tuple(comp, comp, comp, comp), fc.tuple(comp, comp, comp), (qr, v) => {
        fc.pre(Math.hypot(...qr) > 0.1);
        const q = quatNormalize(qr as Quat);
        const viaServer = enuVecToThree(quatRotate(q, v as Vec3));
        const viaPage = rotateVec(enuQuatToThree(q), sensorVecToModel(v));
        expectVec(viaPage, viaServer, 9);
      }),
    );
  });

  it('q and −q map to the same rotation; a degenerate quaternion becomes the identity', () => {
    const q = quatFromAxisAngle([0.3, -0.5, 0.8], 1.1);
    const neg: Quat = [-q[0], -q[1], -q[2], -q[3]];
    expectVec(worldAxis(neg, MODEL_AXES.nose), worldAxis(q, MODEL_AXES.nose));
    expect(enuQuatToThree([0, 0, 0, 0])).toEqual([0, 0, 0, 1]);
    expect(enuQuatToThree([NaN, 0, 0, 0])).toEqual([0, 0, 0, 1]);
  });

  it('Euler z-y\'-x\'\' readouts agree with the server (degrees)', () => {
    const q = quatNormalize([0.8, 0.1, -0.3, 0.5]);
    const e = eulerZyxDeg(q);
    const s = quatToEulerZYX(q);
    const r2d = 180 / Math.PI;
    expect(e.yaw).toBeCloseTo(s[0] * r2d, 9);
    expect(e.pitch).toBeCloseTo(s[1] * r2d, 9);
    expect(e.roll).toBeCloseTo(s[2] * r2d, 9);
    expect(eulerZyxDeg(quatFromAxisAngle([0, 0, 1], D90)).yaw).toBeCloseTo(90, 9);
  });

  it('recenter: the offset turns the nose towards the viewer about Up only', () => {
    const q = quatFromAxisAngle([0, 0, 1], 0.7); // nose 40° north of East
    const head = enuQuatToThree(q);
    const toViewer = [0.3, 0.4, 1]; // camera in front-south, a bit above
    const off = recenterYawOffset(head, toViewer);
    const nose = rotateVec(multiplyXyzw(off, head), MODEL_AXES.nose);
    const h = Math.hypot(toViewer[0], toViewer[2]);
    expectVec(nose, [toViewer[0] / h, 0, toViewer[2] / h]);
    expect(off[0]).toBe(0);
    expect(off[2]).toBe(0);
    // Nose straight up: no heading, no offset.
    expect(recenterYawOffset(enuQuatToThree(quatFromAxisAngle([0, 1, 0], -D90)), toViewer)).toEqual([0, 0, 0, 1]);
  });
});
