import { describe, it, expect } from 'vitest';
import { join } from 'node:path';
import { smoothOffline } from '../../server/src/fusion/offline-smoother.js';
import { VqfFilter } from '../../server/src/fusion/vqf-filter.js';
import { readTrial } from '../../server/src/dataset/trial-reader.js';
import { augmentTrial, SYNTHETIC_CASES } from '../../server/src/dataset/augment.js';
import { evaluateTrial, trialSeries } from '../../server/src/cli/trial-evaluation.js';
import type { SampleSeries } from '../../server/src/cli/sample-series.js';
import type { Trial } from '../../server/src/dataset/trial-reader.js';
import { DEFAULT_FILTER_NAME } from '../../server/src/fusion/filter-registry.js';
import { scoreTrial } from '../../server/src/dataset/broad-metric.js';
import { ImuError } from '../../server/src/errors.js';
import { quatIntegrateGyro, quatRotateInverse, quatAngleBetween, type Quat } from '../../server/src/math/quat.js';
import type { Vec3 } from '../../server/src/math/vec3.js';

const DEG = Math.PI / 180;

/** Synthetic recording: 5 s still, then slow rotation, gyro bias 0.015 rad/s on each axis. */
function synthetic(seconds: number, dt: number, field: (t: number) => Vec3 = () => [0, 20, -40]): { input: Parameters<typeof smoothOffline>[0]; truth: Float64Array } {
  const n = Math.round(seconds / dt);
  const t = new Float64Array(n), gyr = new Float64Array(3 * n), acc = new Float64Array(3 * n), mag = new Float64Array(3 * n);
  const truth = new Float64Array(4 * n);
  let q: Quat = [1, 0, 0, 0];
  const w: Vec3 = [0, 0, 0], a: Vec3 = [0, 0, 0], m: Vec3 = [0, 0, 0];
  for (let i = 0; i < n; i++) {
    const ti = i * dt;
    const on = ti > 5 ? 1 : 0;
    w[0] = on * 0.3 * Math.sin(0.5 * ti); w[1] = on * 0.4 * Math.cos(0.3 * ti); w[2] = on * 0.5 * Math.sin(0.2 * ti);
    q = quatIntegrateGyro(q, w, dt);
    quatRotateInverse(q, [0, 0, 9.81], a);
    quatRotateInverse(q, field(ti), m);
    t[i] = ti;
    for (let k = 0; k < 3; k++) { gyr[3 * i + k] = w[k] + 0.015; acc[3 * i + k] = a[k]; mag[3 * i + k] = m[k]; }
    truth.set(q, 4 * i);
  }
  return { input: { t, gyr, acc, mag, length: n }, truth };
}

function maxError(est: Float64Array, truth: Float64Array, from: number, to: number): number {
  let worst = 0;
  for (let i = from; i < to; i++) {
    const a = Array.from(est.subarray(4 * i, 4 * i + 4)) as Quat;
    const b = Array.from(truth.subarray(4 * i, 4 * i + 4)) as Quat;
    worst = Math.max(worst, quatAngleBetween(a, b));
  }
  return (worst * 180) / Math.PI;
}

/** 9D total of the smoother over `series` (as runOffline feeds it: held magnetometer rows) with these heading settings, deg. */
function offline9DWith(tr: Trial, series: SampleSeries, heading: Parameters<typeof smoothOffline>[1]['heading']): number {
  const held = new Float64Array(series.mag);
  for (let k = 3; k < held.length; k++) if (Number.isNaN(held[k])) held[k] = held[k - 3];
  const q = smoothOffline({ t: series.t, gyr: series.gyr, acc: series.acc, mag: held, length: series.n }, { useMag: true, heading });
  return scoreTrial(q, tr, { sixD: false }).total_deg;
}

/** A synthetic case of a bundled trial (CSV rows) with the online and offline 9D totals, deg. */
function syntheticCase(trialName: string, caseName: string): { tr: Trial; series: SampleSeries; online: number; offline: number } {
  const base = readTrial(join(__dirname, `../../data/broad/${trialName}.csv.gz`));
  const tr = augmentTrial(base, SYNTHETIC_CASES.find((c) => c.name === caseName)!);
  const series = trialSeries(tr, 'csv');
  const online = evaluateTrial(tr, { filter: DEFAULT_FILTER_NAME, feed: 'csv', useMag: true }, series).score.total_deg;
  const offline = evaluateTrial(tr, { filter: DEFAULT_FILTER_NAME, feed: 'csv', useMag: true, offline: true }, series).score.total_deg;
  return { tr, series, online, offline };
}

describe('smoothOffline', () => {
  it('is accurate from the first second where the online filter still lacks the bias (9D, synthetic)', () => {
    const dt = 0.01;
    const { input, truth } = synthetic(120, dt);
    const off = smoothOffline(input, { useMag: true });
    const f = new VqfFilter({ restBiasEstEnabled: false });
    const online = new Float64Array(4 * input.length);
    const q: Quat = [1, 0, 0, 0];
    for (let i = 0; i < input.length; i++) {
      const g = Array.from(input.gyr.subarray(3 * i, 3 * i + 3)) as Vec3;
      const a = Array.from(input.acc.subarray(3 * i, 3 * i + 3)) as Vec3;
      const m = Array.from(input.mag.subarray(3 * i, 3 * i + 3)) as Vec3;
      f.update(g, a, m, dt);
      online.set(f.getQuat(q), 4 * i);
    }
    const window = [Math.round(10 / dt), Math.round(40 / dt)] as const;
    expect(maxError(online, truth, ...window)).toBeGreaterThan(1);
    expect(maxError(off, truth, ...window)).toBeLessThan(0.5);
    expect(maxError(off, truth, 0, input.length)).toBeLessThan(0.5);
  });

  it('beats the online filter on a real trial, 9D and 6D', () => {
    const tr = readTrial(join(__dirname, '../../data/broad/16_undisturbed_fast_translation_B.csv.gz'));
    const f = new VqfFilter();
    const est = new Float64Array(4 * tr.length);
    const q: Quat = [1, 0, 0, 0];
    for (let i = 0; i < tr.length; i++) {
      const g = Array.from(tr.gyr.subarray(3 * i, 3 * i + 3)) as Vec3;
      const a = Array.from(tr.acc.subarray(3 * i, 3 * i + 3)) as Vec3;
      f.update(g, a, null, 0.0035);
      est.set(f.getQuat(q), 4 * i);
    }
    const on6 = scoreTrial(est, tr, { sixD: true });
    const off6 = scoreTrial(smoothOffline(tr, { useMag: false }), tr, { sixD: true });
    const off9 = scoreTrial(smoothOffline(tr, { useMag: true }), tr, { sixD: false });
    expect(off6.inclination_deg).toBeLessThan(on6.inclination_deg);
    expect(off6.total_deg).toBeLessThan(on6.total_deg);
    expect(off9.total_deg).toBeLessThan(1);
  });

  it('drops a 20 s magnetic disturbance (norm +40 %, heading 50° off) with a margin, keeping heading within 0.5°', () => {
    const dt = 0.01;
    const c = Math.cos(50 * DEG), s = Math.sin(50 * DEG);
    const disturbed: Vec3 = [1.4 * -s * 20, 1.4 * c * 20, 1.4 * -40];
    const { input, truth } = synthetic(120, dt, (t) => (t >= 60 && t < 80 ? disturbed : [0, 20, -40]));
    expect(maxError(smoothOffline(input, { useMag: true }), truth, 0, input.length)).toBeLessThan(0.5);
    // Without the field gate (tolerances huge, nothing taken from the online filter's heading) the disturbance pulls the heading far off.
    const ungated = smoothOffline(input, { useMag: true, heading: { fieldNormTol: 10, fieldDipTol: 10, onlineHeadingNoise: 0 } });
    expect(maxError(ungated, truth, Math.round(60 / dt), Math.round(80 / dt))).toBeGreaterThan(5);
  });

  it('builds on the online filter where the median test cannot see a disturbance: a magnet attached from the start', () => {
    // 40 µT in the sensor frame from the first row: the recording's median field is the disturbed
    // one. The smoother used to lose heading here (100° against the online filter's 21°).
    const base = readTrial(join(__dirname, '../../data/broad/05_undisturbed_slow_rotation_with_breaks_B.csv.gz'));
    const tr = augmentTrial(base, { kind: 'offset', name: 'offset40-start', offsetUt: 40, fromFraction: 0 });
    const f = new VqfFilter();
    const est = new Float64Array(4 * tr.length);
    const q: Quat = [1, 0, 0, 0];
    const m: Vec3 = [0, 0, 0];
    for (let i = 0; i < tr.length; i++) {
      const g = Array.from(tr.gyr.subarray(3 * i, 3 * i + 3)) as Vec3;
      const a = Array.from(tr.acc.subarray(3 * i, 3 * i + 3)) as Vec3;
      m[0] = tr.mag[3 * i];
      m[1] = tr.mag[3 * i + 1];
      m[2] = tr.mag[3 * i + 2];
      f.update(g, a, m, 1 / tr.rateHz);
      est.set(f.getQuat(q), 4 * i);
    }
    const online = scoreTrial(est, tr, { sixD: false }).total_deg;
    const offline = scoreTrial(smoothOffline(tr, { useMag: true }), tr, { sixD: false }).total_deg;
    expect(online).toBeGreaterThan(10);
    expect(offline).toBeLessThan(online);
    expect(offline).toBeLessThan(15);
  });

  it('is not worse than the online filter where the online heading was unverified: a magnet attached from the start, fast motion', () => {
    // 21~offset40-start: the online filter trusts the disturbed field at rest (its reference is not
    // verified yet) and is 100° off until its hard-iron fit is accepted. Taken as a measurement of
    // δ, that heading pulled the smoother 36° off into the motion (16.4° against 13.5° online).
    const base = readTrial(join(__dirname, '../../data/broad/21_undisturbed_fast_combined.csv.gz'));
    const tr = augmentTrial(base, SYNTHETIC_CASES.find((c) => c.name === 'offset40-start')!);
    const online = evaluateTrial(tr, { filter: DEFAULT_FILTER_NAME, feed: 'csv', useMag: true }).score.total_deg;
    const offline = evaluateTrial(tr, { filter: DEFAULT_FILTER_NAME, feed: 'csv', useMag: true, offline: true }).score.total_deg;
    expect(offline).toBeLessThanOrEqual(online);
    // With the unverified online heading as evidence (the old rule: nor is its reference, the
    // magnet's field, compared with the earth's, nor the fitted offset taken back over the raw
    // field, which then needs no bridge) the smoother is worse here.
    expect(offline9DWith(tr, trialSeries(tr, 'csv'), { onlineVerifiedOnly: 0, onlineSameReference: 0, backdateOffset: 0 })).toBeGreaterThan(online);
  });

  it('is not worse than the online filter where the online filter gives in to a disturbed field: a magnet attached halfway', () => {
    // 16~offset40-half: the online filter mutes the disturbed field for magMaxRejectionTime (60 s),
    // then gives in to it in the rest at the end and turns 76° off there (unscored). Taken as a
    // measurement of δ, that heading pulled the smoother's random walk up to 19° off within the
    // scored motion (6.3° against 0.7° online on the product path).
    const { tr, series, online, offline } = syntheticCase('16_undisturbed_fast_translation_B', 'offset40-half');
    expect(offline).toBeLessThanOrEqual(online + 0.01);
    expect(offline9DWith(tr, series, { onlineUndisturbedOnly: 0 })).toBeGreaterThan(online + 2);
  });

  it('gives the field after a new hard-iron offset a bias of its own: a magnet attached halfway, fast motion', () => {
    // 21~offset40-half: the online fit (41 µT for 40) leaves the corrected field 6° off at the
    // rest at the end; taken as δ's measurement with no bias of its own, it pulled the smoother's
    // heading 5–8° off through the scored motion of the second half (5.3° against 3.9° online).
    const { tr, series, online, offline } = syntheticCase('21_undisturbed_fast_combined', 'offset40-half');
    expect(offline).toBeLessThan(online);
    expect(offline9DWith(tr, series, { hardIronBias: 0 })).toBeGreaterThan(online + 0.5);
  });

  it('takes a fitted offset back over the raw field before the fit where it explains it: a small magnet from the start', () => {
    // 07~offset5-start: the online filter fits the 5 µT offset only after 110 s; the raw field
    // before passes the tolerances, and as the one field without a bias of its own it anchored δ
    // 10–14° off (10.6° against 9.8° online on the product path).
    const { tr, series, online, offline } = syntheticCase('07_undisturbed_fast_rotation_B', 'offset5-start');
    expect(offline).toBeLessThan(online);
    expect(offline9DWith(tr, series, { backdateOffset: 0 })).toBeGreaterThan(online);
  });

  it('does not take a magnet field at rest for the earth field: a room dipole 10 cm from the path, fast rotation', () => {
    // 07~dipole10cm: the head rests near the dipole at both ends, so the rest field is the
    // recording's median and passed the median test 46° off, anchoring δ at both ends (35.5°
    // against 22.8° online). The field in motion disagrees with it (45 µT against 41 µT).
    const { tr, series, online, offline } = syntheticCase('07_undisturbed_fast_rotation_B', 'dipole10cm');
    expect(offline).toBeLessThan(online);
    expect(offline9DWith(tr, series, { motionReferenceRate: 0 })).toBeGreaterThan(online + 5);
  });

  it('rejects too-short or inconsistent input with IMU_ERR_BAD_OPTION', () => {
    const z = new Float64Array(3);
    const code = (fn: () => void): unknown => { try { fn(); } catch (e) { return e instanceof ImuError ? e.code : e; } return 'no error'; };
    expect(code(() => smoothOffline({ t: new Float64Array(1), gyr: z, acc: z, mag: z, length: 1 }, { useMag: false }))).toBe('IMU_ERR_BAD_OPTION');
    expect(code(() => smoothOffline({ t: new Float64Array(2), gyr: z, acc: z, mag: z, length: 2 }, { useMag: false }))).toBe('IMU_ERR_BAD_OPTION');
    const two = { t: new Float64Array(2), gyr: new Float64Array(6), acc: new Float64Array(6), mag: new Float64Array(6), length: 2 };
    expect(code(() => smoothOffline(two, { useMag: true, params: { tauAcc: -1 } }))).toBe('IMU_ERR_BAD_OPTION');
    expect(code(() => smoothOffline(two, { useMag: true, heading: { headingDrift: -1 } }))).toBe('IMU_ERR_BAD_OPTION');
    expect(code(() => smoothOffline(two, { useMag: true, heading: { nope: 1 } as never }))).toBe('IMU_ERR_BAD_OPTION');
  });
});
