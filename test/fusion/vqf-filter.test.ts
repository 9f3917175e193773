import { describe, it, expect } from 'vitest';
import { join } from 'node:path';
import { VqfFilter, DEFAULT_VQF_PARAMS } from '../../server/src/fusion/vqf-filter.js';
import { readTrial, type Trial } from '../../server/src/dataset/trial-reader.js';
import { scoreTrial } from '../../server/src/dataset/broad-metric.js';
import { augmentTrial } from '../../server/src/dataset/augment.js';
import { runFilter, seriesFromTrial } from '../../server/src/cli/sample-series.js';
import { ImuError } from '../../server/src/errors.js';
import {
  quatIntegrateGyro, quatRotateInverse, quatAngleBetween, quatFromEulerZYX, quatToEulerZYX, quatMultiply, quatConjugate,
  quatNorm, quatIsFinite, type Quat,
} from '../../server/src/math/quat.js';
import type { Vec3 } from '../../server/src/math/vec3.js';

const DEG = Math.PI / 180;
const FIELD: Vec3 = [0, 20, -40]; // µT, ENU: north and down

interface SimOptions {
  dt?: number;
  seconds: number;
  bias?: number;
  rate?: (t: number, out: Vec3) => void;
  field?: (t: number) => Vec3;
  q0?: Quat;
  magEvery?: number;
  useMag?: boolean;
  each?: (t: number, f: VqfFilter, truth: Quat) => void;
}

/** Noise-free synthetic IMU driven through `f`; returns the final true orientation. */
function simulate(f: VqfFilter, o: SimOptions): Quat {
  const dt = o.dt ?? 0.005;
  let q: Quat = o.q0 ? [...o.q0] : [1, 0, 0, 0];
  const w: Vec3 = [0, 0, 0], g: Vec3 = [0, 0, 0], a: Vec3 = [0, 0, 0], m: Vec3 = [0, 0, 0];
  const steps = Math.round(o.seconds / dt);
  for (let i = 0; i < steps; i++) {
    const t = i * dt;
    if (o.rate) o.rate(t, w);
    q = quatIntegrateGyro(q, w, dt);
    quatRotateInverse(q, [0, 0, 9.81], a);
    quatRotateInverse(q, o.field ? o.field(t) : FIELD, m);
    for (let k = 0; k < 3; k++) g[k] = w[k] + (o.bias ?? 0);
    const magNow = o.useMag !== false && i % (o.magEvery ?? 1) === 0;
    f.update(g, a, magNow ? m : null, dt);
    o.each?.(t, f, q);
  }
  return q;
}

const slowRotation = (t: number, w: Vec3): void => {
  w[0] = 0.3 * Math.sin(0.5 * t);
  w[1] = 0.4 * Math.cos(0.3 * t);
  w[2] = 0.5 * Math.sin(0.2 * t);
};

function headingError(est: Quat, truth: Quat): number {
  const e = quatMultiply(est, quatConjugate(truth));
  return Math.abs(2 * Math.atan2(e[3], Math.abs(e[0]) < 1e-12 ? 1e-12 : e[0])) / DEG;
}


/**
 * Runs `f` over the trial's CSV rows, the magnetometer on every row or (`sparse`) only on rows where
 * it changed, as the device sends it; `onSample` after each update. Returns the 9D total error, °.
 */
function runOnTrial(f: VqfFilter, trial: Trial, sparse: boolean, onSample?: () => void): number {
  const est = new Float64Array(4 * trial.length);
  const g: Vec3 = [0, 0, 0], a: Vec3 = [0, 0, 0], m: Vec3 = [0, 0, 0];
  const q: Quat = [1, 0, 0, 0];
  for (let i = 0; i < trial.length; i++) {
    const k = 3 * i;
    let changed = i === 0;
    for (let c = 0; c < 3; c++) {
      g[c] = trial.gyr[k + c];
      a[c] = trial.acc[k + c];
      m[c] = trial.mag[k + c];
      if (i > 0 && trial.mag[k + c] !== trial.mag[k + c - 3]) changed = true;
    }
    f.update(g, a, !sparse || changed ? m : null, i > 0 ? trial.t[i] - trial.t[i - 1] : 1 / trial.rateHz);
    est.set(f.getQuat(q), 4 * i);
    onSample?.();
  }
  return scoreTrial(est, trial, { sixD: false }).total_deg;
}
describe('VqfFilter', () => {
  it('is registered as vqf, uses mag, and starts right after one sample on a tilted sensor', () => {
    const f = new VqfFilter();
    expect(f.name).toBe('vqf');
    expect(f.usesMag).toBe(true);
    const truth = quatFromEulerZYX(0, 20 * DEG, -30 * DEG);
    const a = quatRotateInverse(truth, [0, 0, 9.81]);
    f.update([0, 0, 0], a, null, 0.01);
    const e = quatToEulerZYX(f.getQuat());
    expect(e[1] / DEG).toBeCloseTo(20, 6);
    expect(e[2] / DEG).toBeCloseTo(-30, 6);
  });

  it('detects rest in the rest phase of a real trial and not during fast motion', () => {
    const tr = readTrial(join(__dirname, '../../data/broad/07_undisturbed_fast_rotation_B.csv.gz'));
    const f = new VqfFilter();
    let restAtStart = 0, startRows = 0, restFast = 0, fastRows = 0;
    const g: Vec3 = [0, 0, 0], a: Vec3 = [0, 0, 0];
    const firstMove = tr.movement.indexOf(1);
    for (let i = 0; i < tr.length; i++) {
      for (let k = 0; k < 3; k++) { g[k] = tr.gyr[3 * i + k]; a[k] = tr.acc[3 * i + k]; }
      f.update(g, a, null, 0.0035);
      if (tr.t[i] > 3 && i < firstMove - 300) { startRows++; if (f.getFlags().rest) restAtStart++; }
      if (Math.hypot(g[0], g[1], g[2]) > 2) { fastRows++; if (f.getFlags().rest) restFast++; }
    }
    expect(startRows).toBeGreaterThan(1000);
    expect(restAtStart / startRows).toBeGreaterThan(0.95);
    expect(fastRows).toBeGreaterThan(1000);
    expect(restFast).toBe(0);
  });

  it('estimates a constant 0.02 rad/s gyro bias at rest within 1e-3 rad/s', () => {
    const f = new VqfFilter();
    simulate(f, { seconds: 30, bias: 0.02 });
    expect(f.getFlags().rest).toBe(true);
    for (const b of f.getFlags().bias!) expect(b).toBeCloseTo(0.02, 3);
    expect(f.getRate()[0]).toBeCloseTo(0, 3);
  });

  it('estimates the same bias in slow rotation (never at rest) within 2e-3 rad/s', () => {
    const f = new VqfFilter();
    let everRest = false;
    simulate(f, { seconds: 240, bias: 0.02, rate: slowRotation, each: (_t, ff) => { everRest ||= ff.getFlags().rest!; } });
    expect(everRest).toBe(false);
    for (const b of f.getFlags().bias!) expect(Math.abs(b - 0.02)).toBeLessThan(2e-3);
  });

  it('flags a 20 s magnetic disturbance and keeps heading error bounded while it lasts', () => {
    const run = (reject: boolean): { flagged: number; maxErr: number } => {
      const f = new VqfFilter({ magDistRejectionEnabled: reject });
      let flagged = 0, n = 0, maxErr = 0;
      const c = Math.cos(50 * DEG), s = Math.sin(50 * DEG);
      const disturbed: Vec3 = [1.4 * (c * FIELD[0] - s * FIELD[1]), 1.4 * (s * FIELD[0] + c * FIELD[1]), 1.4 * FIELD[2]];
      simulate(f, {
        seconds: 100, rate: slowRotation,
        field: (t) => (t >= 60 && t < 80 ? disturbed : FIELD),
        each: (t, ff, truth) => {
          if (t >= 61 && t < 80) { n++; if (ff.getFlags().magDisturbed) flagged++; maxErr = Math.max(maxErr, headingError(ff.getQuat(), truth)); }
        },
      });
      return { flagged: flagged / n, maxErr };
    };
    const on = run(true);
    const off = run(false);
    expect(on.flagged).toBeGreaterThan(0.95);
    expect(on.maxErr).toBeLessThan(2);
    expect(off.maxErr).toBeGreaterThan(10);
  });

  it('removes a magnet fixed to the sensor from the first sample (hard iron fitted from rotation)', () => {
    const offset: Vec3 = [18, -14, 19]; // 30 µT, beside and below the sensor
    const run = (params: Partial<typeof DEFAULT_VQF_PARAMS>): number => {
      const f = new VqfFilter(params);
      let maxErr = 0;
      const m: Vec3 = [0, 0, 0];
      const dt = 0.005;
      let q: Quat = [1, 0, 0, 0];
      const w: Vec3 = [0, 0, 0], a: Vec3 = [0, 0, 0];
      for (let i = 0; i < 120 / dt; i++) {
        const t = i * dt;
        slowRotation(t, w);
        q = quatIntegrateGyro(q, w, dt);
        quatRotateInverse(q, [0, 0, 9.81], a);
        quatRotateInverse(q, FIELD, m);
        for (let k = 0; k < 3; k++) m[k] += offset[k];
        f.update(w, a, m, dt);
        if (t >= 60) maxErr = Math.max(maxErr, headingError(f.getQuat(), q));
      }
      return maxErr;
    };
    expect(run({})).toBeLessThan(1);
    expect(run({ magHardIronTau: 0 })).toBeGreaterThan(5);
  });

  it('magHardIronKeepSameFieldHeading: on trial 33 the fitted magnet leaves the field learnt at rest, and the heading is kept', () => {
    // 33: the field is learnt at rest (unverified), then a magnet is attached to the sensor in the
    // motion; its fit (27 µT) moves the offset beyond the norm tolerance while the fitted field is
    // the one learnt at rest. Off, the heading start-up runs again from the first corrected samples.
    const trial = readTrial(join(__dirname, '../../data/broad/33_disturbed_attached_magnet_2cm.csv.gz'));
    const run = (keep: boolean): { total: number; restarts: number } => {
      const f = new VqfFilter({ magHardIronKeepSameFieldHeading: keep });
      let restarts = 0, lastInit = Infinity;
      const total = runOnTrial(f, trial, true, () => {
        const kInit = f.getState().kMagInit; // 1/N of the start-up's running mean: a rise is a restart
        if (kInit > lastInit) restarts++;
        lastInit = kInit;
      });
      return { total, restarts };
    };
    const keep = run(true), old = run(false);
    expect(old.restarts).toBe(1);
    expect(keep.restarts).toBe(0);
    expect(keep.total).toBeLessThan(old.total - 0.3);
  });

  it('magHardIronKeepSameFieldHeading: what a magnet attached at rest pulled the heading by is undone once its fit shows the same field', () => {
    // Trial 05 with 20 µT appearing 5 s before the first motion: the field learnt before it is
    // unverified, the disturbed field moves the heading at reduced gain until the fit; off, the
    // heading start-up runs again, on, only the disturbed field's pull is taken back.
    const base = readTrial(join(__dirname, '../../data/broad/05_undisturbed_slow_rotation_with_breaks_B.csv.gz'));
    const from = (base.movement.indexOf(1) - Math.round(5 * base.rateHz)) / base.length;
    const trial = augmentTrial(base, { kind: 'offset', name: 'offset20-before-motion', offsetUt: 20, fromFraction: from });
    const s = seriesFromTrial(trial);
    const total = (keep: boolean): number => scoreTrial(runFilter(s, { filter: 'vqf', useMag: true, params: { magHardIronKeepSameFieldHeading: keep } }).quats, trial, { sixD: false }).total_deg;
    expect(total(false)).toBeGreaterThan(5);
    expect(total(true)).toBeLessThan(2.5);
  });

  it('gives 6D (mag null) and 9D from the same class: only 9D finds north', () => {
    const q0 = quatFromEulerZYX(90 * DEG, 10 * DEG, 5 * DEG);
    const f9 = new VqfFilter();
    const f6 = new VqfFilter();
    const t9 = simulate(f9, { seconds: 20, q0 });
    simulate(f6, { seconds: 20, q0, useMag: false });
    expect(headingError(f9.getQuat(), t9)).toBeLessThan(0.5);
    expect(headingError(f6.getQuat(), t9)).toBeGreaterThan(85);
    const e6 = quatToEulerZYX(f6.getQuat());
    expect(e6[1] / DEG).toBeCloseTo(10, 3);
    expect(e6[2] / DEG).toBeCloseTo(5, 3);
  });

  it('uses mag arriving at 100 Hz with 1 kHz jittery gyro/acc', () => {
    const f = new VqfFilter();
    const q0 = quatFromEulerZYX(-120 * DEG, 0, 0);
    let q: Quat = [...q0];
    const w: Vec3 = [0, 0, 0.2], a: Vec3 = [0, 0, 0], m: Vec3 = [0, 0, 0];
    let seed = 1;
    const rnd = (): number => ((seed = (seed * 16807) % 2147483647) / 2147483647);
    let sinceMag = 0;
    for (let i = 0; i < 30000; i++) {
      const dt = 0.001 * (0.9 + 0.2 * rnd());
      q = quatIntegrateGyro(q, w, dt);
      quatRotateInverse(q, [0, 0, 9.81], a);
      quatRotateInverse(q, FIELD, m);
      sinceMag += dt;
      const magNow = sinceMag >= 0.01;
      if (magNow) sinceMag = 0;
      f.update(w, a, magNow ? m : null, dt);
    }
    expect(headingError(f.getQuat(), q)).toBeLessThan(0.5);
  });

  it('scores the same with mag only on rows where it changed as with mag on every row (held sample)', () => {
    // Like the device (AK8963 at 100 Hz under a 1 kHz IMU), give mag only when new: the filter
    // holds the last sample, carried with the gyro, so nothing is lost. Without the hold this
    // trial's total error grows from 1.8° to 3.2°.
    const trial = readTrial(join(__dirname, '../../data/broad/33_disturbed_attached_magnet_2cm.csv.gz'));
    const run = (sparse: boolean): number => runOnTrial(new VqfFilter(), trial, sparse);
    const full = run(false);
    expect(Math.abs(run(true) - full)).toBeLessThan(0.2);
    expect(full).toBeLessThan(2.2);
  });

  it('getState/setState (through JSON) reproduces identical outputs', () => {
    const tr = readTrial(join(__dirname, '../../data/broad/02_undisturbed_slow_rotation_B.csv.gz'));
    const feed = (f: VqfFilter, from: number, to: number, out?: number[]): void => {
      for (let i = from; i < to; i++) {
        const g = Array.from(tr.gyr.subarray(3 * i, 3 * i + 3)) as Vec3;
        const a = Array.from(tr.acc.subarray(3 * i, 3 * i + 3)) as Vec3;
        const m = Array.from(tr.mag.subarray(3 * i, 3 * i + 3)) as Vec3;
        f.update(g, a, i % 3 ? null : m, 0.0035);
        out?.push(...f.getQuat(), ...f.getRate());
      }
    };
    const f = new VqfFilter();
    feed(f, 0, 20000);
    const snap = JSON.parse(JSON.stringify(f.getState()));
    const g = new VqfFilter();
    g.setState(snap);
    const outA: number[] = [];
    const outB: number[] = [];
    feed(f, 20000, 23000, outA);
    feed(g, 20000, 23000, outB);
    expect(outB).toEqual(outA);
    expect(g.getFlags()).toEqual(f.getFlags());
  });

  it('never lets NaN out: zero/NaN acc, NaN gyro, zero/NaN mag, bad dt', () => {
    const f = new VqfFilter();
    const inputs: [Vec3, Vec3, Vec3 | null, number][] = [
      [[0, 0, 0], [0, 0, 0], [0, 0, 0], 0.01],
      [[NaN, 0, 0], [0, 0, 9.8], [NaN, 1, 1], 0.01],
      [[0.1, 0, 0], [NaN, NaN, NaN], [10, 0, 0], 0.01],
      [[0.1, 0, 0], [0, 0, 9.8], [0, 0, 40], 0.01],
      [[0.1, 0, 0], [0, 0, 9.8], [10, 0, 0], NaN],
      [[0.1, 0, 0], [0, 0, 9.8], [10, 0, 0], 0],
      [[0.1, 0, 0], [0, 0, 9.8], [10, 0, 0], 1e6],
      [[Infinity, 0, 0], [0, 0, Infinity], [Infinity, 0, 0], 0.01],
      [[1e300, 0, 0], [0, 0, 1e300], [1e300, 0, 0], 0.01],
      [[0, 0, 0], [0, 0, -9.8], [0, 20, -40], 0.01],
    ];
    for (let rep = 0; rep < 50; rep++) {
      for (const [g, a, m, dt] of inputs) {
        f.update(g, a, m, dt);
        const q = f.getQuat();
        expect(quatIsFinite(q)).toBe(true);
        expect(quatNorm(q)).toBeCloseTo(1, 9);
        expect(f.getRate().every(Number.isFinite)).toBe(true);
        expect(f.getFlags().bias!.every(Number.isFinite)).toBe(true);
      }
    }
  });

  it('validates params and state with IMU_ERR_BAD_OPTION naming the option', () => {
    const code = (fn: () => void): unknown => { try { fn(); } catch (e) { return e instanceof ImuError ? [e.code, e.details?.option] : e; } return 'no error'; };
    expect(code(() => new VqfFilter({ tauAcc: -1 }))).toEqual(['IMU_ERR_BAD_OPTION', 'tauAcc']);
    expect(code(() => new VqfFilter({ nope: 1 } as never))).toEqual(['IMU_ERR_BAD_OPTION', 'nope']);
    expect(code(() => new VqfFilter().setParams({ restBiasEstEnabled: 'yes' }))).toEqual(['IMU_ERR_BAD_OPTION', 'restBiasEstEnabled']);
    expect(code(() => new VqfFilter().setState({ dt: 1 }))).toEqual(['IMU_ERR_BAD_OPTION', 'state']);
    const f = new VqfFilter();
    f.setParams({ tauMag: 5 });
    expect(f.getParams()).toEqual({ ...DEFAULT_VQF_PARAMS, tauMag: 5 });
  });

  it('reset returns to the initial state', () => {
    const f = new VqfFilter();
    const fresh = JSON.stringify(f.getState());
    simulate(f, { seconds: 5, rate: slowRotation, bias: 0.01 });
    expect(JSON.stringify(f.getState())).not.toBe(fresh);
    f.reset();
    expect(JSON.stringify(f.getState())).toBe(fresh);
    expect(quatAngleBetween(f.getQuat(), [1, 0, 0, 0])).toBe(0);
  });
});
