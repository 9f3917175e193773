/**
 * Writes the synthetic disturbance sets (server/src/dataset/augment.ts) as trial CSVs:
 * `npx tsx scripts/make-synthetic-sets.ts [OUTDIR]` (default data/synthetic/, not committed;
 * rerun to recreate). Then `python3 scripts/vqf_reference.py baseline --merge --out
 * data/baselines/vqf-reference.json data/synthetic/*.csv.gz` scores the reference VQF on them, and
 * `imu-bridge eval data/synthetic/*.csv.gz` ours.
 */
import { mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { gzipSync } from 'node:zlib';
import { readTrial } from '../server/src/dataset/trial-reader.js';
import { augmentTrial, SYNTHETIC_BASE_TRIALS, SYNTHETIC_CASES, trialToCsv } from '../server/src/dataset/augment.js';

const root = join(import.meta.dirname, '..');
const outDir = process.argv[2] ?? join(root, 'data', 'synthetic');
mkdirSync(outDir, { recursive: true });
for (const name of SYNTHETIC_BASE_TRIALS) {
  const trial = readTrial(join(root, 'data', 'broad', `${name}.csv.gz`));
  for (const c of SYNTHETIC_CASES) {
    const syn = augmentTrial(trial, c);
    writeFileSync(join(outDir, `${syn.name}.csv.gz`), gzipSync(trialToCsv(syn), { level: 4 }));
  }
  console.log(`${name}: ${SYNTHETIC_CASES.length} cases`);
}
