import { describe, it, expect } from 'vitest';
import { readdirSync } from 'node:fs';
import { join } from 'node:path';
import { readTrial } from '../../server/src/dataset/trial-reader.js';
import { synthDump } from '../../server/src/dataset/synth-dump.js';
import { scoreTrial } from '../../server/src/dataset/broad-metric.js';
import { runFilter, seriesAndCountersFromDump, seriesFromTrial } from '../../server/src/cli/sample-series.js';
import { DEVICE_DEFAULT_ACCEL_FS_G } from '../../server/src/protocol/frames.js';

const DIR = join(__dirname, '../../data/broad');
const files = readdirSync(DIR).filter((f) => f.endsWith('.csv.gz')).sort();

// The product path: the bytes the device sends at its default ranges (synth), decoded like the
// bridge decodes them, fused by the default filter; against the same filter on the trial CSV.
describe('product path (device dump at default ranges → decode → fuse) against the CSV path', () => {
  it('the firmware default accelerometer range is ±16 g', () => {
    expect(DEVICE_DEFAULT_ACCEL_FS_G).toBe(16);
  });

  for (const file of files) {
    it(`${file}: within 0.2° total, no sample lost or clipped`, () => {
      const trial = readTrial(join(DIR, file));
      const { series, counters } = seriesAndCountersFromDump(synthDump(trial));
      expect(series.n).toBe(trial.length);
      expect(counters).toMatchObject({ clipped: 0, duplicates: 0, lost: 0, no_info: 0 });
      const viaDump = scoreTrial(runFilter(series, { filter: 'vqf', useMag: true }).quats, trial, { sixD: false });
      const viaCsv = scoreTrial(runFilter(seriesFromTrial(trial), { filter: 'vqf', useMag: true }).quats, trial, { sixD: false });
      expect(Math.abs(viaDump.total_deg - viaCsv.total_deg)).toBeLessThan(0.2);
    }, 120_000);
  }
});
