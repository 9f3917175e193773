import { describe, it, expect } from 'vitest';
import { MagHardIronEstimator } from '../../server/src/fusion/mag-hard-iron.js';
import { quatIntegrateGyro, quatRotateInverse, type Quat } from '../../server/src/math/quat.js';
import type { Vec3 } from '../../server/src/math/vec3.js';

const CFG = { tau: 20, ridge: 0.05, maxResidual: 0.15, maxResidualRatio: 0.5, minTime: 5, changeTime: 2, minSpread: 0, minSpreadKnown: 0 };
const dt = 0.01;
const H: Vec3 = [0, 20, -40];

const TUMBLE = (t: number): Vec3 => [0.6 * Math.sin(0.5 * t), 0.8 * Math.cos(0.3 * t), 1.0 * Math.sin(0.2 * t)];

/** Rotates through a slow tumbling motion for `seconds`, feeding R⁻¹·field(t) + b. */
function feed(e: MagHardIronEstimator, seconds: number, b: Vec3, field: (t: number) => Vec3 = () => H, gyr: (t: number) => Vec3 = TUMBLE): void {
  let q: Quat = [1, 0, 0, 0];
  const m: Vec3 = [0, 0, 0];
  for (let i = 0; i < seconds / dt; i++) {
    const t = i * dt;
    q = quatIntegrateGyro(q, gyr(t), dt);
    quatRotateInverse(q, field(t), m);
    setInput(e, [dt, q[0], q[1], q[2], q[3], m[0] + b[0], m[1] + b[1], m[2] + b[2]]);
    e.update();
  }
}

/** Writes one reading into the estimator's input slots. */
function setInput(e: MagHardIronEstimator, v: number[]): void {
  for (let i = 0; i < v.length; i++) e.input[i] = v[i];
}

describe('MagHardIronEstimator', () => {
  it('finds a sensor-fixed offset from rotation and the field in the earth frame', () => {
    const e = new MagHardIronEstimator(CFG);
    feed(e, 30, [12, -9, 15]);
    expect(e.hasAccepted).toBe(true);
    expect(Math.hypot(e.offset[0] - 12, e.offset[1] + 9, e.offset[2] - 15)).toBeLessThan(0.2);
    expect(Math.hypot(e.field[0] - H[0], e.field[1] - H[1], e.field[2] - H[2])).toBeLessThan(0.2);
    expect(e.residual).toBeLessThan(0.01);
  });

  it('accepts nothing before minTime or without rotation, and no offset where there is none', () => {
    const e = new MagHardIronEstimator(CFG);
    for (let i = 0; i < 1000; i++) {
      setInput(e, [dt, 1, 0, 0, 0, 5, 20, -40]);
      e.update();
    } // 10 s at rest: an offset cannot be told from the field
    expect(Math.hypot(e.offset[0], e.offset[1], e.offset[2])).toBeLessThan(0.5);
    const f = new MagHardIronEstimator(CFG);
    feed(f, 30, [0, 0, 0]);
    expect(Math.hypot(f.offset[0], f.offset[1], f.offset[2])).toBeLessThan(0.05);
  });

  it('with the heading known, waits for rotation about every axis before a first offset (minSpreadKnown)', () => {
    // Turning about z only leaves the offset's z unobservable (spread 0 in that direction).
    const yaw = (t: number): Vec3 => [0, 0, 0.8 * Math.sin(0.3 * t)];
    const strict = { ...CFG, minSpreadKnown: 0.05 };
    const unknown = new MagHardIronEstimator(strict);
    feed(unknown, 30, [12, -9, 0], () => H, yaw);
    expect(unknown.hasAccepted).toBe(true);
    const known = new MagHardIronEstimator(strict);
    known.headingKnown = true;
    feed(known, 30, [12, -9, 0], () => H, yaw);
    expect(known.hasAccepted).toBe(false);
    // Rotation about every axis determines it: accepted with the heading known too.
    feed(known, 30, [12, -9, 0]);
    expect(known.hasAccepted).toBe(true);
    expect(Math.hypot(known.offset[0] - 12, known.offset[1] + 9, known.offset[2])).toBeLessThan(0.3);
  });

  it('takes no field that turns in the earth frame (a magnet in the room) for a hard iron', () => {
    const e = new MagHardIronEstimator(CFG);
    feed(e, 30, [0, 0, 0], (t) => [25 * Math.sin(0.7 * t), 20 + 25 * Math.cos(0.7 * t), -40]);
    expect(e.hasAccepted).toBe(false);
  });

  it('getState/setState (through JSON) continues identically; reset forgets', () => {
    const a = new MagHardIronEstimator(CFG);
    feed(a, 12, [5, 5, 5]);
    const b = new MagHardIronEstimator(CFG);
    b.setState(JSON.parse(JSON.stringify(a.getState())));
    feed(a, 10, [5, 5, 5]);
    feed(b, 10, [5, 5, 5]);
    expect(Array.from(b.offset)).toEqual(Array.from(a.offset));
    a.reset();
    expect(a.hasAccepted).toBe(false);
    expect(Array.from(a.offset)).toEqual([0, 0, 0]);
    expect(() => b.setState({} as never)).toThrow(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION' }));
  });
});
