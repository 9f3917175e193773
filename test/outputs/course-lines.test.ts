import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { courseAccLine, courseEaLine, courseFixed, courseFlatLine, courseGyrLine, courseQcLine, courseTiltDeg } from '../../server/src/outputs/course-lines.js';
import { courseToEnu, enuToCourse } from '../../server/src/protocol/text-stream-parser.js';
import { quatAngleBetween, quatFromAxisAngle, quatMultiply, quatNormalize, quatRotate, quatRotateInverse, type Quat } from '../../server/src/math/quat.js';

const DEG = Math.PI / 180;

describe('course lines', () => {
  it('prints numbers as printf("%.3f") on the Teensy', () => {
    expect(courseFixed(0.70710678)).toBe('0.707');
    expect(courseFixed(-0.0004)).toBe('-0.000');
    expect(courseFixed(12)).toBe('12.000');
    expect(courseFixed(NaN)).toBe('nan');
  });

  it('QC: our ENU identity (board flat) is R_x(−90°) in the course frame; upright is the course identity', () => {
    expect(courseQcLine([1, 0, 0, 0])).toBe('QC 0.707 -0.707 0.000 0.000');
    expect(courseQcLine(quatFromAxisAngle([1, 0, 0], Math.PI / 2))).toMatch(/^QC 1\.000 -?0\.000 -?0\.000 -?0\.000$/);
    // Turning about ENU up (yaw) is turning about the course's y.
    const yaw = quatFromAxisAngle([0, 0, 1], 30 * DEG);
    const upright = quatFromAxisAngle([1, 0, 0], Math.PI / 2);
    const q = enuToCourse(quatMultiply(yaw, upright));
    expect(quatAngleBetween(q, quatFromAxisAngle([0, 1, 0], 30 * DEG))).toBeLessThan(1e-12);
  });

  it('enuToCourse inverts courseToEnu and keeps the up axis: ENU z ↔ course y', () => {
    fc.assert(
      fc.property(fc.tuple(fc.double({ min: -1, max: 1, noNaN: true }), fc.double({ min: -1, max: 1, noNaN: true }), fc.double({ min: -1, max: 1, noNaN: true }), fc.double({ min: 0.1, max: 1, noNaN: true })), ([x, y, z, w]) => {
        const q = quatNormalize([w, x, y, z] as Quat);
        expect(quatAngleBetween(courseToEnu(enuToCourse(q)), q)).toBeLessThan(1e-9);
        // The sensor axis that points up in ENU points up (y) in the course frame.
        const upInSensor = quatRotateInverse(q, [0, 0, 1]);
        expect(quatRotate(enuToCourse(q), upInSensor)[1]).toBeCloseTo(1, 9);
      }),
    );
  });

  it('EA is the documented tilt: R = Rz(−roll)·Rx(−pitch) takes gravity (course y) into the sensor frame', () => {
    for (const [p, r] of [
      [30, 20],
      [-45, 60],
      [10, -80],
    ]) {
      // a = Rz(−r)·Rx(−p)·(0, g, 0)
      const qWorldToSensor = quatMultiply(quatFromAxisAngle([0, 0, 1], -r * DEG), quatFromAxisAngle([1, 0, 0], -p * DEG));
      const acc = quatRotate(qWorldToSensor, [0, 9.81, 0]);
      const t = courseTiltDeg(acc);
      expect(t[0]).toBeCloseTo(p, 9);
      expect(t[1]).toBe(0);
      expect(t[2]).toBeCloseTo(r, 9);
    }
    expect(courseEaLine([0, 9.81, 0])).toBe('EA -0.000 0.000 0.000');
    // Any tilt with the sensor's y up (a_y > 0): Ry(yaw)·Rx(pitch)·Rz(roll), sensor → world as the
    // course's viewer applies EA, turns the measured gravity onto up. (Past 90° of roll the course's
    // formula flips pitch and roll both; its viewer warns that "weird rotation may happen" there.)
    fc.assert(
      fc.property(fc.tuple(fc.double({ min: -1, max: 1, noNaN: true }), fc.double({ min: -1, max: 1, noNaN: true }), fc.double({ min: -1, max: 1, noNaN: true })), (a) => {
        const n = Math.hypot(...a);
        fc.pre(n > 0.1 && a[1] > 0.05);
        const [p, , r] = courseTiltDeg(a);
        const q = quatMultiply(quatFromAxisAngle([1, 0, 0], p * DEG), quatFromAxisAngle([0, 0, 1], r * DEG));
        expect(quatRotate(q, [a[0] / n, a[1] / n, a[2] / n])[1]).toBeCloseTo(1, 6);
      }),
    );
  });

  it('FLAT, GYR (deg/s from rad/s) and ACC lines', () => {
    expect(courseFlatLine({ gyrDeg: 1, accDeg: -2.5, compDeg: 0.0004 })).toBe('FLAT 1.000 -2.500 0.000');
    expect(courseGyrLine([Math.PI, 0, -Math.PI / 2])).toBe('GYR: 180.000 0.000 -90.000');
    expect(courseAccLine([0.1, 9.81, -0.2])).toBe('ACC: 0.100 9.810 -0.200');
  });
});
