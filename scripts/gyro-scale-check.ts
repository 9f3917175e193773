/**
 * The online gyro scale estimate (`gyroScaleEstEnabled`) against a known scale error: each
 * undisturbed dev trial with its gyro scaled in memory (+1 % on x; −0.5 % on all axes; none), run
 * with the estimate off and on (9D and 6D defaults otherwise), printing the final estimate and the
 * scores. The estimate should approach the injected error plus whatever the recording's own gyro
 * has (the "none" row), and the error should fall. Rows as the firmware sends them.
 *
 *   npx tsx scripts/gyro-scale-check.ts [--trials 02,21]
 */
import { join } from 'node:path';
import { readTrial, type Trial } from '../server/src/dataset/trial-reader.js';
import { SYNTHETIC_BASE_TRIALS } from '../server/src/dataset/augment.js';
import { scoreTrial } from '../server/src/dataset/broad-metric.js';
import { seriesFromTrial } from '../server/src/cli/sample-series.js';
import { VqfFilter } from '../server/src/fusion/vqf-filter.js';
import type { Vec3 } from '../server/src/math/vec3.js';
import type { Quat } from '../server/src/math/quat.js';

const root = join(import.meta.dirname, '..');
const args = process.argv.slice(2);
const only = args.includes('--trials') ? args[args.indexOf('--trials') + 1].split(',') : null;
const CASES: Array<{ name: string; scale: Vec3 }> = [
  { name: 'none', scale: [0, 0, 0] },
  { name: 'x+1%', scale: [0.01, 0, 0] },
  { name: 'all-0.5%', scale: [-0.005, -0.005, -0.005] },
];

/** `trial` with its gyro multiplied by 1 + `scale` per axis (a copy). */
function scaled(trial: Trial, scale: Readonly<Vec3>): Trial {
  const gyr = Float64Array.from(trial.gyr);
  for (let i = 0; i < gyr.length; i++) gyr[i] *= 1 + scale[i % 3];
  return { ...trial, gyr };
}

function run(trial: Trial, on: boolean, useMag: boolean): { incl: number; total: number; scale: Vec3 } {
  const s = seriesFromTrial(trial);
  const f = new VqfFilter({ gyroScaleEstEnabled: on });
  const quats = new Float64Array(4 * s.n);
  const g: Vec3 = [0, 0, 0], a: Vec3 = [0, 0, 0], m: Vec3 = [0, 0, 0];
  const q: Quat = [1, 0, 0, 0];
  for (let i = 0; i < s.n; i++) {
    for (let c = 0; c < 3; c++) {
      g[c] = s.gyr[3 * i + c];
      a[c] = s.acc[3 * i + c];
      m[c] = s.mag[3 * i + c];
    }
    f.update(g, a, useMag && !Number.isNaN(m[0]) ? m : null, s.dt[i]);
    f.getQuat(q);
    quats.set(q, 4 * i);
  }
  const sc = scoreTrial(quats, trial, { sixD: !useMag });
  return { incl: sc.inclination_deg, total: sc.total_deg, scale: f.getGyroScale() };
}

const pct = (v: Vec3): string => v.map((x) => `${x >= 0 ? '+' : ''}${(100 * x).toFixed(2)}`).join('/');
console.log('| case | trial | estimate 9D, % (x/y/z) | 9D total off → on | 9D incl off → on | 6D total off → on | 6D incl off → on |');
console.log('| --- | --- | --- | --- | --- | --- | --- |');
for (const c of CASES) {
  const sums = [0, 0, 0, 0, 0, 0, 0, 0];
  let n = 0;
  for (const name of SYNTHETIC_BASE_TRIALS) {
    if (only && !only.includes(name.slice(0, 2))) continue;
    const t = scaled(readTrial(join(root, 'data', 'broad', `${name}.csv.gz`)), c.scale);
    const r = [run(t, false, true), run(t, true, true), run(t, false, false), run(t, true, false)];
    const v = [r[0].total, r[1].total, r[0].incl, r[1].incl, r[2].total, r[3].total, r[2].incl, r[3].incl];
    v.forEach((x, i) => (sums[i] += x));
    n++;
    const f = (i: number): string => `${v[i].toFixed(3)} → ${v[i + 1].toFixed(3)}`;
    console.log(`| ${c.name} | ${name.slice(0, 2)} | ${pct(r[1].scale)} | ${f(0)} | ${f(2)} | ${f(4)} | ${f(6)} |`);
  }
  const f = (i: number): string => `${(sums[i] / n).toFixed(3)} → ${(sums[i + 1] / n).toFixed(3)}`;
  console.log(`| ${c.name} | mean | | ${f(0)} | ${f(2)} | ${f(4)} | ${f(6)} |`);
}
