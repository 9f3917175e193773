/**
 * Prediction error against horizon (docs/fusion.md): mean 9D total error over the dev trials, as
 * the device sends them, of the estimate pushed h ahead against the reference h later, for
 * h = 0…60 ms, with constant-rate extrapolation and with the damped angular acceleration the
 * pipeline and `eval --predict` use. `npx tsx scripts/prediction-curve.ts`
 */
import { readdirSync } from 'node:fs';
import { join } from 'node:path';
import { readTrial } from '../server/src/dataset/trial-reader.js';
import { scoreQuats } from '../server/src/dataset/broad-metric.js';
import { runFilter } from '../server/src/cli/sample-series.js';
import { trialSeries } from '../server/src/cli/trial-evaluation.js';
import { shiftedReference } from '../server/src/cli/prediction-score.js';
import { DampedAccelerationPredictor, predictOrientation } from '../server/src/fusion/predictor.js';
import type { Quat } from '../server/src/math/quat.js';
import type { Vec3 } from '../server/src/math/vec3.js';

const dir = join(import.meta.dirname, '..', 'data', 'broad');
const horizons = [0, 10, 20, 30, 40, 50, 60];
const sums = horizons.map(() => ({ constant: 0, damped: 0 }));
const files = readdirSync(dir).filter((f) => f.endsWith('.csv.gz')).sort();
for (const f of files) {
  const trial = readTrial(join(dir, f));
  const run = runFilter(trialSeries(trial, 'device'), { filter: 'vqf', useMag: true });
  horizons.forEach((ms, hi) => {
    const h = ms / 1000;
    const { ref, mask } = shiftedReference(trial, h);
    const pc = new Float64Array(4 * trial.length), pd = new Float64Array(4 * trial.length);
    const q: Quat = [1, 0, 0, 0], o: Quat = [1, 0, 0, 0], r: Vec3 = [0, 0, 0];
    const damped = new DampedAccelerationPredictor();
    for (let i = 0; i < trial.length; i++) {
      for (let c = 0; c < 4; c++) q[c] = run.quats[4 * i + c];
      for (let c = 0; c < 3; c++) r[c] = run.rates[3 * i + c];
      damped.update(r, i > 0 ? trial.t[i] - trial.t[i - 1] : 0);
      pc.set(predictOrientation(q, r, h, o), 4 * i);
      pd.set(damped.predict(q, r, h, o), 4 * i);
    }
    sums[hi].constant += scoreQuats(pc, ref, mask, { sixD: false }).total_deg / files.length;
    sums[hi].damped += scoreQuats(pd, ref, mask, { sixD: false }).total_deg / files.length;
  });
}
console.log('| horizon, ms | constant rate, ° | damped acceleration, ° |\n| --- | --- | --- |');
horizons.forEach((ms, i) => console.log(`| ${ms} | ${sums[i].constant.toFixed(3)} | ${sums[i].damped.toFixed(3)} |`));
