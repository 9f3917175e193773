/** PoseCapture on synthetic streams: still poses found by rest (not by time), the rotation between them, a big bias, a board never put down. */
import { describe, expect, it } from 'vitest';
import { PoseCapture, type RestWindow } from '../../server/src/doctor/pose-capture.js';
import { quatFromAxisAngle, quatMultiply, quatRotateInverse, type Quat } from '../../server/src/math/quat.js';
import type { Vec3 } from '../../server/src/math/vec3.js';
import type { ImuSample } from '../../server/src/sample.js';

const DEG = Math.PI / 180;
const G = 9.80665;
const DT = 0.005;
const FIELD: Vec3 = [0, 22, -42];

/** A board (orientation body→world) held, then turned about a body axis with a smooth profile; gyro bias added. */
class Board {
  q: Quat = [1, 0, 0, 0];
  t = 0;
  private seq = 0;
  constructor(private readonly bias: Vec3 = [0, 0, 0]) {}

  private sample(gyr: Vec3): ImuSample {
    this.t += DT;
    return {
      seq: this.seq++ & 0xffff,
      tUs: Math.round(this.t * 1e6),
      t: this.t,
      dt: DT,
      gyr: [gyr[0] + this.bias[0], gyr[1] + this.bias[1], gyr[2] + this.bias[2]],
      acc: quatRotateInverse(this.q, [0, 0, G]),
      mag: quatRotateInverse(this.q, FIELD),
      flags: 0,
    };
  }

  *hold(seconds: number): Generator<ImuSample> {
    for (let i = 0; i < seconds / DT; i++) yield this.sample([0, 0, 0]);
  }

  *turn(axis: Vec3, degrees: number, seconds = 1): Generator<ImuSample> {
    const n = Math.round(seconds / DT);
    for (let i = 0; i < n; i++) {
      const rate = ((degrees * DEG * Math.PI) / (2 * seconds)) * Math.sin((Math.PI * (i + 0.5)) / n);
      quatMultiply(this.q, quatFromAxisAngle(axis, rate * DT), this.q);
      yield this.sample([axis[0] * rate, axis[1] * rate, axis[2] * rate]);
    }
  }
}

function feed(c: PoseCapture, samples: Iterable<ImuSample>): RestWindow[] {
  const out: RestWindow[] = [];
  for (const s of samples) {
    const w = c.push(s);
    if (w !== null) out.push(w);
  }
  return out;
}

describe('PoseCapture', () => {
  it('measures a still pose once rest is detected, then only a new pose after a move', () => {
    const b = new Board();
    const c = new PoseCapture(DT);
    c.expectPose();
    const [first] = feed(c, b.hold(3));
    expect(first.acc[2]).toBeCloseTo(G, 6);
    expect(first.rotation).toBeNull();
    expect(first.seconds).toBeCloseTo(1, 2);
    expect(first.mag![1]).toBeCloseTo(22, 6);
    // Still where it was: no second pose however long it waits.
    c.expectPose();
    expect(feed(c, b.hold(10))).toEqual([]);
    expect(c.state).toBe('waiting');
    // Tipped onto its side (+x up: −90° about body y), then still.
    // Rest comes ~3 s after a move (the low-passes settle, then 1 s quiet), then the 1 s hold.
    const [side] = feed(c, [...b.turn([0, 1, 0], -90), ...b.hold(6)]);
    expect(side.acc[0]).toBeCloseTo(G, 2);
    expect(side.rotation![1] / DEG).toBeCloseTo(-90, 0);
  });

  it('takes a turn about the vertical as a new pose (gravity unchanged) and measures it', () => {
    const b = new Board();
    const c = new PoseCapture(DT);
    c.expectPose();
    feed(c, b.hold(3));
    c.expectPose();
    const [turned] = feed(c, [...b.turn([0, 0, 1], 90), ...b.hold(6)]);
    expect(turned.rotation![2] / DEG).toBeCloseTo(90, 0);
    expect(turned.mag![0]).toBeCloseTo(22, 1); // the field turned −90° in the body frame
  });

  it('measures a board with a 10 °/s gyro bias (reported, removed from the integrated turn)', () => {
    const b = new Board([0, 0, 10 * DEG]);
    const c = new PoseCapture(DT);
    c.expectPose();
    const [first] = feed(c, b.hold(3));
    expect(first.gyr[2] / DEG).toBeCloseTo(10, 6);
    c.expectPose();
    const [turned] = feed(c, [...b.turn([0, 0, 1], 90), ...b.hold(6)]);
    expect(turned.rotation![2] / DEG).toBeCloseTo(90, 0);
  });

  it('never measures a board that keeps moving, and restarts the hold when it moves during it', () => {
    const b = new Board();
    const c = new PoseCapture(DT);
    c.expectPose();
    const moving: ImuSample[] = [];
    for (let k = 0; k < 10; k++) moving.push(...b.turn([1, 0, 0], k % 2 ? 40 : -40, 0.8));
    expect(feed(c, moving)).toEqual([]);
    // Still for 1.2 s (rest after ~1 s, not the 1 s hold), a nudge, then still long enough.
    expect(feed(c, [...b.hold(1.2), ...b.turn([1, 0, 0], 10, 0.3)])).toEqual([]);
    expect(feed(c, b.hold(6))).toHaveLength(1);
  });

  it('rejects a bad sample period', () => {
    expect(() => new PoseCapture(0)).toThrow(/option 'dt'/);
  });
});
