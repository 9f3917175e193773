import { describe, it, expect } from 'vitest';
import { mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { gunzipSync } from 'node:zlib';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { evaluatePrepared, evaluateTrial, prepareTrial } from '../../server/src/cli/trial-evaluation.js';
import { readTrial } from '../../server/src/dataset/trial-reader.js';
import { ImuError } from '../../server/src/errors.js';

// The first 3000 rows of a bundled trial (its start: rest, then motion), as a file of its own.
const all = gunzipSync(readFileSync(join(import.meta.dirname, '../../data/broad/21_undisturbed_fast_combined.csv.gz')));
let cut = 0;
for (let i = 0; i < 3008; i++) cut = all.indexOf(0x0a, cut) + 1;
const PATH = join(mkdtempSync(join(tmpdir(), 'imu-prep-')), 'short.csv');
writeFileSync(PATH, all.subarray(0, cut));

describe('prepareTrial / evaluatePrepared (the two halves of eval\'s pipeline)', () => {
  it('score a trial as evaluateTrial does: the device feed decoded from the posted dump, and the CSV feed', () => {
    const trial = readTrial(PATH);
    for (const o of [{ filter: 'vqf', useMag: true }, { filter: 'vqf', useMag: false, feed: 'csv' as const }]) {
      const p = prepareTrial(PATH, o);
      expect(p.dump === undefined).toBe(o.feed === 'csv');
      // Posted as a worker posts it (structured clone), then scored.
      expect(evaluatePrepared(structuredClone(p), o)).toEqual(evaluateTrial(trial, o));
    }
  });

  it('fail with IMU_ERR_BAD_TRIAL when the dump does not decode to one sample per row', () => {
    const p = prepareTrial(PATH, {});
    const d = p.dump!;
    // The last piece lost: fewer samples than rows.
    const short = { ...p, dump: { bytes: d.bytes, pieceEnds: d.pieceEnds.subarray(0, d.pieceEnds.length - 1) } };
    let err: unknown;
    try {
      evaluatePrepared(short, { filter: 'vqf', useMag: true });
    } catch (e) {
      err = e;
    }
    expect(err).toBeInstanceOf(ImuError);
    expect((err as ImuError).code).toBe('IMU_ERR_BAD_TRIAL');
  });
});
