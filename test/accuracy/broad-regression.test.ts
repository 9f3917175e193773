import { describe, it, expect } from 'vitest';
import { readdirSync } from 'node:fs';
import { join } from 'node:path';
import { readTrial } from '../../server/src/dataset/trial-reader.js';
import { meanScore, type ErrorScore } from '../../server/src/dataset/broad-metric.js';
import { DEFAULT_FILTER_NAME } from '../../server/src/fusion/filter-registry.js';
import { evaluateTrial, trialSeries, type EvalOptions } from '../../server/src/cli/trial-evaluation.js';

// The product path, the same code as `imu-bridge eval`: each trial synthesised into the dump the
// firmware sends at its default ranges and read through the live decoder and unit converter.
const DIR = join(__dirname, '../../data/broad');
const trials = readdirSync(DIR).filter((f) => f.endsWith('.csv.gz')).sort().map((f) => readTrial(join(DIR, f)));
const series = trials.map((tr) => trialSeries(tr, 'device'));

function mean(o: Omit<EvalOptions, 'filter'>): ErrorScore {
  return meanScore(trials.map((tr, i) => evaluateTrial(tr, { filter: DEFAULT_FILTER_NAME, feed: 'device', ...o }, series[i]).score));
}

// Thresholds sit a little above the measured means on this path (`imu-bridge eval data/broad/*.csv.gz`,
// with --no-mag, with --offline): 9D 2.180°/0.697°, 6D incl 0.697° heading 1.805°, offline 9D 1.727°/0.545°.
describe('accuracy of the default filter on the ten bundled BROAD trials, as the device sends them (mean of per-trial RMSE)', () => {
  it('has all ten trials', () => {
    expect(trials.length).toBe(10);
  });

  it('9D: total ≤ 2.25°, inclination ≤ 0.7°', () => {
    const s = mean({ useMag: true });
    expect(s.total_deg).toBeLessThan(2.25);
    expect(s.inclination_deg).toBeLessThan(0.7);
  });

  it('6D: inclination ≤ 0.7°, heading (offset removed) ≤ 1.85°', () => {
    const s = mean({ useMag: false });
    expect(s.inclination_deg).toBeLessThan(0.7);
    expect(s.heading_deg).toBeLessThan(1.85);
  });

  it('offline smoother 9D: total ≤ 1.8°, inclination ≤ 0.6°', () => {
    const s = mean({ useMag: true, offline: true });
    expect(s.total_deg).toBeLessThan(1.8);
    expect(s.inclination_deg).toBeLessThan(0.6);
  });
});
