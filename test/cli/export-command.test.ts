/** `imu-bridge export`: every sample of a dump in SI units with units in the header, the same orientation as `fuse`. */
import { mkdtempSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { gunzipSync } from 'node:zlib';
import { describe, expect, it } from 'vitest';
import { runCli } from '../../server/src/cli/main.js';
import { EXPORT_HEADER } from '../../server/src/cli/export-command.js';
import { readDumpSamples } from '../../server/src/protocol/dump-reader.js';
import { bufferIo } from './helpers.js';

const DUMP = 'test/fixtures/broad07-fast-rotation-10s.dump';
const rows = (path: string): string[][] => readFileSync(path, 'utf8').trim().split('\n').slice(1).map((l) => l.split(','));

describe('export', () => {
  const dir = mkdtempSync(join(tmpdir(), 'imu-export-'));

  it('writes every decoded sample of a dump in SI units, and the orientation fuse gives', async () => {
    const out = join(dir, 'dump.csv');
    const io = bufferIo();
    expect(await runCli(['export', DUMP, '--out', out], io)).toBe(0);
    expect(readFileSync(out, 'utf8').split('\n')[0]).toBe(EXPORT_HEADER);
    expect(EXPORT_HEADER).toContain('gyr_x (rad/s)');
    expect(EXPORT_HEADER).toContain('acc_x (m/s^2)');
    expect(EXPORT_HEADER).toContain('mag_x (uT)');
    expect(io.stdout).toMatch(/dump: \d+ sample frames/);
    const got = rows(out);
    const { samples } = readDumpSamples(readFileSync(DUMP));
    expect(got).toHaveLength(samples.length);
    let withMag = 0;
    samples.forEach((s, i) => {
      const r = got[i];
      expect(Number(r[1])).toBe(s.seq);
      expect(Number(r[2])).toBe(s.flags);
      for (let c = 0; c < 3; c++) {
        expect(Number(r[4 + c])).toBeCloseTo(s.gyr[c], 6);
        expect(Number(r[7 + c])).toBeCloseTo(s.acc[c], 5);
      }
      if (s.mag === null) expect(r.slice(10, 13)).toEqual(['', '', '']);
      else {
        withMag++;
        for (let c = 0; c < 3; c++) expect(Number(r[10 + c])).toBeCloseTo(s.mag[c], 4);
      }
    });
    expect(withMag).toBeGreaterThan(samples.length / 20);
    const fused = join(dir, 'fused.csv');
    expect(await runCli(['fuse', DUMP, '--out', fused], bufferIo())).toBe(0);
    const est = rows(fused);
    expect(est).toHaveLength(got.length);
    est.forEach((e, i) => expect(got[i].slice(13)).toEqual(e.slice(1)));
  });

  it('writes a trial CSV with the recorded values', async () => {
    const trial = 'data/broad/02_undisturbed_slow_rotation_B.csv.gz';
    const out = join(dir, 'trial.csv');
    expect(await runCli(['export', trial, '--out', out, '--no-mag'], bufferIo())).toBe(0);
    const src = gunzipSync(readFileSync(trial)).toString().split('\n').filter((l) => l !== '' && !l.startsWith('#')).slice(1);
    const got = rows(out);
    expect(got).toHaveLength(src.length);
    for (const i of [0, 1, 1000, src.length - 1]) {
      const f = src[i].split(',');
      expect(Number(got[i][0])).toBeCloseTo(Number(f[0]), 6);
      expect(Number(got[i][1])).toBe(i);
      for (let c = 1; c <= 6; c++) expect(Number(got[i][3 + c])).toBeCloseTo(Number(f[c]), 5);
    }
  });
});
