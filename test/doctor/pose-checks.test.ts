/** Pose checks on windows with known answers: healthy readings, an inverted axis, swapped axes, a big bias, no field. */
import { describe, expect, it } from 'vitest';
import { quatFromAxisAngle, quatRotateInverse, quatToRotationVector } from '../../server/src/math/quat.js';
import type { Vec3 } from '../../server/src/math/vec3.js';
import type { RestWindow } from '../../server/src/doctor/pose-capture.js';
import {
  axisAgreementChecks,
  gravityCheck,
  gyroBiasCheck,
  magFieldCheck,
  POSE_STEPS,
  stillGravityCheck,
  strongestAxis,
  turnCheck,
} from '../../server/src/doctor/pose-checks.js';

const DEG = Math.PI / 180;
const G = 9.80665;
const step = (id: string) => POSE_STEPS.find((s) => s.id === id)!;

function win(acc: Vec3, over: Partial<RestWindow> = {}): RestWindow {
  return { acc, gyr: [0, 0, 0], gyrStd: 0.003, mag: null, samples: 1000, seconds: 1, rotation: null, ...over };
}

describe('gravityCheck', () => {
  it('passes +9.81 along the asked axis, with the figure', () => {
    const r = gravityCheck(step('side'), win([9.7, 0.3, -0.2]));
    expect(r.status).toBe('pass');
    expect(r.figure).toMatch(/^\+9\.70 m\/s² along \+x \(\|g\| 9\.71/);
    expect(r.value).toBeCloseTo(9.7, 6);
  });

  it('fails an inverted axis: gravity on −x with +x up', () => {
    const r = gravityCheck(step('side'), win([-9.8, 0, 0]));
    expect(r.status).toBe('fail');
    expect(r.advice).toContain('the x axis is inverted');
  });

  it('fails swapped axes: gravity on y with +x up', () => {
    const r = gravityCheck(step('side'), win([0.2, 9.8, 0]));
    expect(r.status).toBe('fail');
    expect(r.advice).toContain('gravity reads on +y, not +x');
  });

  it('warns a large offset and fails a wrong scale', () => {
    expect(gravityCheck(step('flat'), win([0, 0, G + 1.5])).status).toBe('warn');
    const half = gravityCheck(step('flat'), win([0, 0, G / 2]));
    expect(half.status).toBe('fail');
    expect(half.advice).toContain('0.50 g');
    expect(gravityCheck(step('flat'), win([0, 0, 0.01])).status).toBe('fail');
  });

  it('judges only |g| without a pose', () => {
    expect(stillGravityCheck(win([0, 0, 9.6])).status).toBe('pass');
    expect(stillGravityCheck(win([0, 0, 4.9])).status).toBe('fail');
    expect(strongestAxis([0.1, -3, 2])).toBe('-y');
  });
});

describe('gyroBiasCheck', () => {
  const bias = (dps: Vec3) => win([0, 0, G], { gyr: dps.map((x) => x * DEG) as Vec3 });
  it('passes a small bias, warns beyond 2 °/s, fails beyond 5 °/s (the datasheet tolerance)', () => {
    expect(gyroBiasCheck([bias([0.5, -0.4, 0.1]), bias([0.7, -0.6, 0.1])]).status).toBe('pass');
    expect(gyroBiasCheck([bias([3, 0, 0])]).status).toBe('warn');
    const big = gyroBiasCheck([bias([0, 0, -12])]);
    expect(big.status).toBe('fail');
    expect(big.figure).toMatch(/^\+0\.00, \+0\.00, −12\.00 °\/s/);
  });
  it('fails a gyro that reads exactly zero, skips without a still pose', () => {
    expect(gyroBiasCheck([win([0, 0, G], { gyrStd: 0 })]).status).toBe('fail');
    expect(gyroBiasCheck([]).status).toBe('skip');
  });
});

describe('magFieldCheck', () => {
  it("passes Earth's field, fails zero, warns outside 25–65 µT and a pose-dependent |B|", () => {
    expect(magFieldCheck([47.4, 47.2, 47.6]).status).toBe('pass');
    const zero = magFieldCheck([0, 0, 0]);
    expect(zero.status).toBe('fail');
    expect(zero.advice).toContain('reads zero');
    expect(magFieldCheck([80]).status).toBe('warn');
    expect(magFieldCheck([400]).status).toBe('fail');
    const spread = magFieldCheck([30, 50, 62]);
    expect(spread.status).toBe('warn');
    expect(spread.advice).toContain('hard-iron');
    expect(magFieldCheck([]).status).toBe('skip');
  });
});

describe('turnCheck', () => {
  const turn = step('turn');
  it('passes a left turn about +z, fails it seen backwards, warns a small one', () => {
    expect(turnCheck(turn, win([0, 0, G], { rotation: [0, 0, 90 * DEG] })).status).toBe('pass');
    const back = turnCheck(turn, win([0, 0, G], { rotation: [0, 0, -88 * DEG] }));
    expect(back.status).toBe('fail');
    expect(back.advice).toContain('z axis is inverted');
    expect(turnCheck(turn, win([0, 0, G], { rotation: [0, 0, 20 * DEG] })).status).toBe('warn');
    expect(turnCheck(turn, win([0, 0, G])).status).toBe('skip');
  });
});

describe('axisAgreementChecks', () => {
  const up: Vec3 = [0, 0, G];
  const field: Vec3 = [0, 22, -42];
  /** Windows of a board tipped from +z up by `q` (body frame), the gyro seeing `seen` as the rotation. */
  function pair(axis: Vec3, angle: number, flip: Vec3 = [1, 1, 1]): RestWindow[] {
    const q = quatFromAxisAngle(axis, angle);
    const rot = quatToRotationVector(q);
    return [
      win(up, { mag: field }),
      win(quatRotateInverse(q, up), { mag: quatRotateInverse(q, field), rotation: [rot[0] * flip[0], rot[1] * flip[1], rot[2] * flip[2]] }),
    ];
  }

  it('passes when the gyro-integrated rotation carries gravity and field onto the measured ones', () => {
    const [g, m] = axisAgreementChecks(pair([0, 1, 0], 90 * DEG));
    expect(g.status).toBe('pass');
    expect(g.value as number).toBeLessThan(1e-6);
    expect(m.status).toBe('pass');
  });

  it('fails a gyro axis with the wrong sign (a quarter turn about it lands 180° off)', () => {
    const [g] = axisAgreementChecks(pair([0, 1, 0], 90 * DEG, [1, -1, 1]));
    expect(g.status).toBe('fail');
    expect(g.value as number).toBeCloseTo(180, 0);
    expect(g.advice).toContain('inverted or swapped');
  });

  it('skips when no move tilted the board', () => {
    const [g] = axisAgreementChecks(pair([0, 0, 1], 90 * DEG));
    expect(g.status).toBe('skip');
  });
});
