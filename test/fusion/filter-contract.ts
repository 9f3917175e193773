/** The contract every OrientationFilter must meet, registered into a filter's test file. */
import { it, expect } from 'vitest';
import { quatFromAxisAngle, quatIsFinite, type Quat } from '../../server/src/math/quat.js';
import { vec3IsFinite, type Vec3 } from '../../server/src/math/vec3.js';
import type { OrientationFilter } from '../../server/src/fusion/orientation-filter.js';
import { runConstantRotation, staticReadings } from './synthetic-motion.js';

/** Registers the contract tests shared by every filter. */
export function itMeetsTheFilterContract(make: (params?: object) => OrientationFilter, badParam: object): void {
  const q: Quat = quatFromAxisAngle([0.3, -0.5, 0.8], 0.9);

  it('never emits NaN: zero acc, NaN acc/gyro/mag, zero mag, bad dt', () => {
    const f = make();
    const { acc, mag } = staticReadings(q);
    const inputs: Array<[Vec3, Vec3, Vec3 | null, number]> = [
      [[0, 0, 0], [0, 0, 0], null, 0.01],
      [[0.1, 0, 0], [0, 0, 0], [0, 0, 0], 0.01],
      [[NaN, 0, 0], acc, mag, 0.01],
      [[0.1, 0.2, 0.3], [NaN, 1, 1], mag, 0.01],
      [[0.1, 0.2, 0.3], acc, [NaN, 0, 1], 0.01],
      [[0.1, 0.2, 0.3], acc, mag, NaN],
      [[0.1, 0.2, 0.3], acc, mag, 0],
      [[0.1, 0.2, 0.3], acc, mag, -1],
      [[0.1, 0.2, 0.3], [Infinity, 0, 0], null, 0.01],
      [[0.1, 0.2, 0.3], acc, mag, 0.01],
      [[0, 0, 0], [0, 0, 0], [0, 0, 0], 0.01],
    ];
    for (const [g, a, m, dt] of inputs) {
      f.update(g, a, m, dt);
      expect(quatIsFinite(f.getQuat())).toBe(true);
      expect(vec3IsFinite(f.getRate())).toBe(true);
    }
  });

  it('setState(getState()) restores the filter exactly, through JSON', () => {
    const a = make();
    runConstantRotation(a, q, [0.2, -0.4, 0.6], 50, 0.005);
    const b = make();
    b.setState(JSON.parse(JSON.stringify(a.getState())) as object);
    for (let i = 0; i < 20; i++) {
      const { acc, mag } = staticReadings(q);
      a.update([0.1, 0.2, -0.3], acc, mag, 0.005);
      b.update([0.1, 0.2, -0.3], acc, mag, 0.005);
    }
    expect(b.getQuat()).toEqual(a.getQuat());
    expect(b.getState()).toEqual(a.getState());
  });

  it('rejects a malformed state with IMU_ERR_BAD_OPTION', () => {
    const f = make();
    expect(() => f.setState({})).toThrowError(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION' }));
    expect(() => f.setState(null as unknown as object)).toThrowError(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION' }));
  });

  it('reset() returns to the initial state', () => {
    const fresh = make();
    const f = make();
    runConstantRotation(f, q, [0.2, -0.4, 0.6], 20, 0.005);
    f.reset();
    expect(f.getState()).toEqual(fresh.getState());
  });

  it('validates params by name, and unknown params, with IMU_ERR_BAD_OPTION', () => {
    const key = Object.keys(badParam)[0];
    expect(() => make(badParam)).toThrowError(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION', details: { option: key } }));
    expect(() => make({ noSuchParam: 1 })).toThrowError(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION' }));
    const f = make();
    const before = f.getParams();
    expect(() => f.setParams(badParam)).toThrowError(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION' }));
    expect(f.getParams()).toEqual(before);
  });
}
