import { describe, it, expect } from 'vitest';
import { createHash } from 'node:crypto';
import { readFileSync } from 'node:fs';
import { iterateDumpSamples, readDumpSamples } from '../../server/src/protocol/dump-reader.js';
import { synthDump } from '../../server/src/dataset/synth-dump.js';
import { readTrial } from '../../server/src/dataset/trial-reader.js';
import { trialWindow, type FixtureEntry } from '../fixtures/make-fixtures.js';

const FIXTURES = new URL('../fixtures/', import.meta.url).pathname;
const DATA = new URL('../../data/broad/', import.meta.url).pathname;
const entries = JSON.parse(readFileSync(`${FIXTURES}fixtures.json`, 'utf8')) as FixtureEntry[];

describe('readDumpSamples on the canned fixtures', () => {
  it('has the fixtures listed in fixtures.json', () => {
    expect(entries.length).toBeGreaterThanOrEqual(3);
    expect(entries.some((e) => e.expect.dropped > 0)).toBe(true);
  });

  for (const e of entries) {
    it(`decodes ${e.file} as built (${e.expect.samples} samples, ${e.expect.dropped} dropped)`, () => {
      const buf = readFileSync(`${FIXTURES}${e.file}`);
      expect(createHash('sha256').update(buf).digest('hex')).toBe(e.sha256);
      const { samples, info, counters } = readDumpSamples(buf);
      expect(samples.length).toBe(e.expect.samples);
      expect(info).toMatchObject({ kind: 'info', gyroFsDps: 2000, accelFsG: 16, rateHz: 286 });
      expect(counters.frames - counters.samples).toBe(e.expect.infos);
      expect(counters.lost).toBe(e.expect.lost);
      expect(counters.resets).toBe(e.expect.resets);
      expect(counters.crc_errors + counters.resyncs + counters.bad_frames).toBe(e.expect.dropped);
      expect(counters.no_info).toBe(0);
      // Device time stays continuous across the damage: gaps show in t, not in a reset clock.
      const last = samples[samples.length - 1];
      expect(last.t).toBeCloseTo((e.expect.samples + e.expect.lost - 1) * 0.0035, 4);
    });
  }

  it('the clean fixtures are exactly what synthDump makes today (regenerate with make-fixtures.ts)', () => {
    for (const e of entries.filter((x) => x.expect.dropped === 0)) {
      const win = trialWindow(readTrial(`${DATA}${e.trial}.csv.gz`), e.startS, e.seconds);
      expect(synthDump(win).equals(readFileSync(`${FIXTURES}${e.file}`))).toBe(true);
    }
  });

  it('iterateDumpSamples yields the same samples in any chunking', () => {
    const buf = readFileSync(`${FIXTURES}${entries[2].file}`);
    const all = readDumpSamples(buf).samples;
    expect([...iterateDumpSamples(buf, 7)]).toEqual(all);
    expect([...iterateDumpSamples(buf)]).toEqual(all);
  });

  it('never throws on arbitrary bytes and reports the damage', () => {
    const r = readDumpSamples(Buffer.from('this is not a dump\n\0\0\x01\x02\x03\0', 'latin1'));
    expect(r.samples).toEqual([]);
    expect(r.info).toBeNull();
    expect(r.warnings.length).toBeGreaterThan(0);
  });
});
