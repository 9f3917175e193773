import { describe, it, expect } from 'vitest';
import { readdirSync } from 'node:fs';
import { join } from 'node:path';
import { readTrial, type Trial } from '../../server/src/dataset/trial-reader.js';
import { scoreTrial, meanScore, type ErrorScore } from '../../server/src/dataset/broad-metric.js';
import { VqfFilter } from '../../server/src/fusion/vqf-filter.js';
import { smoothOffline } from '../../server/src/fusion/offline-smoother.js';
import type { Vec3 } from '../../server/src/math/vec3.js';
import type { Quat } from '../../server/src/math/quat.js';

const DIR = join(__dirname, '../../data/broad');
const trials: Trial[] = readdirSync(DIR).filter((f) => f.endsWith('.csv.gz')).sort().map((f) => readTrial(join(DIR, f)));

/** The online filter fed row by row, dt from t, mag every row (9D) or never (6D). */
function runOnline(tr: Trial, useMag: boolean): Float64Array {
  const f = new VqfFilter();
  const est = new Float64Array(4 * tr.length);
  const g: Vec3 = [0, 0, 0], a: Vec3 = [0, 0, 0], m: Vec3 = [0, 0, 0];
  const q: Quat = [1, 0, 0, 0];
  for (let i = 0; i < tr.length; i++) {
    for (let k = 0; k < 3; k++) {
      g[k] = tr.gyr[3 * i + k];
      a[k] = tr.acc[3 * i + k];
      m[k] = tr.mag[3 * i + k];
    }
    f.update(g, a, useMag ? m : null, i === 0 ? tr.t[1] - tr.t[0] : tr.t[i] - tr.t[i - 1]);
    est.set(f.getQuat(q), 4 * i);
  }
  return est;
}

// Thresholds sit a little above the measured means (9D 2.27°/0.694°, 6D incl 0.694° heading 1.80°, offline 9D 1.73°/0.55°).
describe('accuracy on the ten bundled BROAD trials (mean of per-trial RMSE)', () => {
  it('has all ten trials', () => {
    expect(trials.length).toBe(10);
  });

  it('online VQF 9D: total ≤ 2.3°, inclination ≤ 0.7°', () => {
    const s = meanScore(trials.map((tr) => scoreTrial(runOnline(tr, true), tr, { sixD: false })));
    expect(s.total_deg).toBeLessThan(2.3);
    expect(s.inclination_deg).toBeLessThan(0.7);
  });

  it('online VQF 6D: inclination ≤ 0.7°, heading (offset removed) ≤ 1.85°', () => {
    const s = meanScore(trials.map((tr) => scoreTrial(runOnline(tr, false), tr, { sixD: true })));
    expect(s.inclination_deg).toBeLessThan(0.7);
    expect(s.heading_deg).toBeLessThan(1.85);
  });

  it('offline smoother 9D: total ≤ 1.8°, inclination ≤ 0.6°', () => {
    const scores: ErrorScore[] = trials.map((tr) => scoreTrial(smoothOffline(tr, { useMag: true }), tr, { sixD: false }));
    const s = meanScore(scores);
    expect(s.total_deg).toBeLessThan(1.8);
    expect(s.inclination_deg).toBeLessThan(0.6);
  });
});
