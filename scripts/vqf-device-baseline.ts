/**
 * The reference VQF's scores on the product path: each dev trial and each synthetic case
 * (server/src/dataset/augment.ts, made in memory) synthesised into the device's dump and decoded by
 * the live decoder, exactly as `imu-bridge eval` feeds our filter, then run through the authors'
 * implementation (PyPI `vqf`, default parameters, the magnetometer only on rows with a new sample,
 * at the device's field rate) and scored with our BROAD metric. The CSV baseline
 * (data/baselines/vqf-reference.json) feeds the recorded values with the field on every row, as in
 * the VQF paper; this one tells the filter's difference from the feed's.
 *
 *   npx tsx scripts/vqf-device-baseline.ts [--out data/baselines/vqf-reference-device.json]
 */
import { mkdtempSync, readdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { spawnSync } from 'node:child_process';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { readTrial, type Trial } from '../server/src/dataset/trial-reader.js';
import { augmentTrial, SYNTHETIC_BASE_TRIALS, SYNTHETIC_CASES } from '../server/src/dataset/augment.js';
import { trialSeries } from '../server/src/cli/trial-evaluation.js';
import { scoreTrial } from '../server/src/dataset/broad-metric.js';

const root = join(import.meta.dirname, '..');
const outArg = process.argv.indexOf('--out');
const out = outArg >= 0 ? process.argv[outArg + 1] : join(root, 'data', 'baselines', 'vqf-reference-device.json');
const dir = mkdtempSync(join(tmpdir(), 'vqf-device-'));
const round4 = (v: number): number => Math.round(v * 1e4) / 1e4;
/** The same object with its keys (and its objects' keys) sorted, as the CSV baseline's file is written. */
const sortKeys = (v: unknown): unknown =>
  v !== null && typeof v === 'object' ? Object.fromEntries(Object.keys(v).sort().map((k) => [k, sortKeys((v as Record<string, unknown>)[k])])) : v;

try {
  const devDir = join(root, 'data', 'broad');
  const dev = readdirSync(devDir).filter((f) => f.endsWith('.csv.gz')).sort().map((f) => readTrial(join(devDir, f)));
  const trials: Trial[] = [...dev];
  for (const name of SYNTHETIC_BASE_TRIALS) {
    const base = dev.find((t) => t.name === name);
    if (!base) throw new Error(`synthetic base trial ${name} is not in data/broad`);
    for (const c of SYNTHETIC_CASES) trials.push(augmentTrial(base, c));
  }
  // File names: the trial's index (its name holds '~').
  trials.forEach((trial, k) => {
    const s = trialSeries(trial, 'device');
    const rows = new Float64Array(9 * s.n);
    let newMag = 0;
    for (let i = 0; i < s.n; i++) {
      for (let c = 0; c < 3; c++) {
        rows[9 * i + c] = s.gyr[3 * i + c];
        rows[9 * i + 3 + c] = s.acc[3 * i + c];
        const m = s.mag[3 * i + c];
        rows[9 * i + 6 + c] = Number.isFinite(m) ? m : 0;
      }
      if (Number.isFinite(s.mag[3 * i])) newMag++;
    }
    writeFileSync(join(dir, `${k}.f64`), rows);
    const span = s.t[s.n - 1] - s.t[0];
    writeFileSync(join(dir, `${k}.json`), JSON.stringify({ gyrTs: 1 / trial.rateHz, magTs: span / Math.max(1, newMag - 1) }));
  });
  const py = spawnSync('python3', [join(root, 'scripts', 'vqf_reference.py'), 'quats', dir], { stdio: ['ignore', 'inherit', 'inherit'] });
  if (py.status !== 0) throw new Error(`vqf_reference.py quats failed (${py.status}): is the vqf package installed (pip install vqf)?`);
  const version = spawnSync('python3', ['-c', 'import importlib.metadata as m; print(m.version("vqf"))'], { encoding: 'utf8' }).stdout.trim();
  const result: Record<string, unknown> = {
    source: `reference VQF (PyPI vqf ${version}, default parameters) on the product path: each trial as the device sends it, decoded by the live decoder, the magnetometer on rows with a new sample (scripts/vqf-device-baseline.ts)`,
  };
  const r9: Record<string, unknown> = {}, r6: Record<string, unknown> = {};
  trials.forEach((trial, k) => {
    for (const [mode, acc] of [['q9', r9], ['q6', r6]] as const) {
      const buf = readFileSync(join(dir, `${k}.${mode}.f64`));
      const q = new Float64Array(buf.buffer, buf.byteOffset, buf.byteLength / 8);
      const sc = scoreTrial(Float64Array.from(q), trial, { sixD: mode === 'q6' });
      acc[trial.name] = { heading: round4(sc.heading_deg), inclination: round4(sc.inclination_deg), total: round4(sc.total_deg) };
    }
  });
  result['6D'] = r6;
  result['9D'] = r9;
  writeFileSync(out, `${JSON.stringify(sortKeys(result), null, 1)}\n`);
  console.log(`${out}: ${trials.length} trials`);
} finally {
  rmSync(dir, { recursive: true, force: true });
}
