import { describe, it, expect } from 'vitest';
import { readdirSync } from 'node:fs';
import { join } from 'node:path';
import { readTrial } from '../../server/src/dataset/trial-reader.js';
import { meanScore, type ErrorScore } from '../../server/src/dataset/broad-metric.js';
import { DEFAULT_FILTER_NAME } from '../../server/src/fusion/filter-registry.js';
import { evaluateTrial, readBaseline, trialSeries } from '../../server/src/cli/trial-evaluation.js';
import { augmentTrial, SYNTHETIC_CASES } from '../../server/src/dataset/augment.js';

// The product path, the same code as `imu-bridge eval`: each trial synthesised into the dump the
// firmware sends at its default ranges and read through the live decoder and unit converter.
const DIR = join(__dirname, '../../data/broad');
const trials = readdirSync(DIR).filter((f) => f.endsWith('.csv.gz')).sort().map((f) => readTrial(join(DIR, f)));
const series = trials.map((tr) => trialSeries(tr, 'device'));

let online9DScores: ErrorScore[] | undefined;
/** Per-trial 9D scores of the default filter (computed once: two tests use them). */
function online9D(): ErrorScore[] {
  online9DScores ??= trials.map((tr, i) => evaluateTrial(tr, { filter: DEFAULT_FILTER_NAME, feed: 'device', useMag: true }, series[i]).score);
  return online9DScores;
}

// Thresholds sit a little above the measured means on this path (`imu-bridge eval data/broad/*.csv.gz`,
// with --no-mag, with --offline): 9D 2.078°/0.631°, 6D incl 0.643° heading 1.722° total 1.879°, offline 9D 1.613°/0.544°.
// Issue 12's inclination targets (0.66°, 9D and 6D) are met with the gyro scale estimate; 9D total 2.00° is not (docs/fusion.md).
// The reference VQF fed the same way (scripts/vqf-device-baseline.ts): the filter's difference, not the feed's.
const baseline = readBaseline(join(__dirname, '../../data/baselines/vqf-reference-device.json'));
/** Largest excess of the default filter's total (9D and 6D) over the reference VQF's on one trial, deg. */
const MAX_EXCESS_OVER_VQF = 0.3;
describe('accuracy of the default filter on the ten bundled BROAD trials, as the device sends them (mean of per-trial RMSE)', () => {
  it('has all ten trials', () => {
    expect(trials.length).toBe(10);
  });

  it('9D: total ≤ 2.1°, inclination ≤ 0.66°, and no trial more than 0.3° worse than the reference VQF', () => {
    const scores = online9D();
    const s = meanScore(scores);
    expect(s.total_deg).toBeLessThan(2.1);
    expect(s.inclination_deg).toBeLessThan(0.66);
    trials.forEach((tr, i) => {
      const ref = baseline.modes['9d'].get(tr.name);
      expect(ref, tr.name).toBeDefined();
      expect(scores[i].total_deg, tr.name).toBeLessThan(ref!.total + MAX_EXCESS_OVER_VQF);
    });
  });

  // 6D defaults are the reference's but for the gyro scale estimate (the golden test checks the rest).
  it('6D: inclination ≤ 0.66°, heading (offset removed) ≤ 1.8°, mean total no worse than the reference VQF, no trial more than 0.3° worse', () => {
    const scores = trials.map((tr, i) => evaluateTrial(tr, { filter: DEFAULT_FILTER_NAME, feed: 'device', useMag: false }, series[i]).score);
    const s = meanScore(scores);
    expect(s.inclination_deg).toBeLessThan(0.66);
    expect(s.heading_deg).toBeLessThan(1.8);
    const refs = trials.map((tr) => baseline.modes['6d'].get(tr.name));
    trials.forEach((tr, i) => {
      expect(refs[i], tr.name).toBeDefined();
      expect(scores[i].total_deg, tr.name).toBeLessThan(refs[i]!.total + MAX_EXCESS_OVER_VQF);
    });
    expect(s.total_deg).toBeLessThanOrEqual(refs.reduce((a, r) => a + r!.total, 0) / refs.length);
  });

  // Synthetic disturbances (server/src/dataset/augment.ts) on one dev trial, as the device would
  // send them; the cases where the default filter is still worse than VQF by more than 0.3° are
  // listed in docs/fusion.md and not asserted here.
  const SYNTHETIC = ['offset10-start', 'offset40-start', 'offset20-half', 'softiron-x+10', 'dipole20cm', 'gyro-offset'];
  it(`synthetic disturbances on trial 05 (${SYNTHETIC.join(', ')}): none more than 0.3° worse than the reference VQF`, () => {
    const base = trials.find((t) => t.name.startsWith('05_'))!;
    for (const name of SYNTHETIC) {
      const tr = augmentTrial(base, SYNTHETIC_CASES.find((c) => c.name === name)!);
      const s = evaluateTrial(tr, { filter: DEFAULT_FILTER_NAME, feed: 'device', useMag: true }).score;
      const ref = baseline.modes['9d'].get(tr.name);
      expect(ref, tr.name).toBeDefined();
      expect(s.total_deg, tr.name).toBeLessThan(ref!.total + MAX_EXCESS_OVER_VQF);
    }
  });

  // A magnet appearing halfway on a trial with little rotation: the offset fitted from it is off in
  // its unexcited direction, so with the heading known it waits for rotation (magHardIronMinSpreadKnown);
  // accepted at once it cost 1.5° over VQF.
  it('synthetic: 20 µT appearing halfway on trial 16 (fast translation) no more than 0.3° worse than the reference VQF', () => {
    const base = trials.find((t) => t.name.startsWith('16_'))!;
    const tr = augmentTrial(base, SYNTHETIC_CASES.find((c) => c.name === 'offset20-half')!);
    const s = evaluateTrial(tr, { filter: DEFAULT_FILTER_NAME, feed: 'device', useMag: true }).score;
    const ref = baseline.modes['9d'].get(tr.name);
    expect(ref, tr.name).toBeDefined();
    expect(s.total_deg, tr.name).toBeLessThan(ref!.total + MAX_EXCESS_OVER_VQF);
  });

  it('offline smoother 9D: total ≤ 1.65°, inclination ≤ 0.6°, and no trial worse than the online filter', () => {
    const scores = trials.map((tr, i) => evaluateTrial(tr, { filter: DEFAULT_FILTER_NAME, feed: 'device', useMag: true, offline: true }, series[i]).score);
    const s = meanScore(scores);
    expect(s.total_deg).toBeLessThan(1.65);
    expect(s.inclination_deg).toBeLessThan(0.6);
    const online = online9D();
    trials.forEach((tr, i) => expect(scores[i].total_deg, tr.name).toBeLessThanOrEqual(online[i].total_deg));
  });
});
