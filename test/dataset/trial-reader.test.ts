import { describe, it, expect } from 'vitest';
import { mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { gunzipSync, gzipSync } from 'node:zlib';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { parseTrial, readTrial } from '../../server/src/dataset/trial-reader.js';
import { ImuError } from '../../server/src/errors.js';

const HEADER = 't,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z,quat_w,quat_x,quat_y,quat_z,movement';
const TEXT = [
  '# trial: demo_trial',
  '# description: two rows',
  '# sampling_rate_hz: 100',
  HEADER,
  '0.00,0.1,0.2,0.3,0,0,9.8,10,20,-40,,,,,0',
  '0.01,0.4,0.5,0.6,0.1,0.2,9.7,11,21,-41,1,0,0,0,1',
  '',
].join('\n');

function codeOf(f: () => unknown): string | undefined {
  try {
    f();
  } catch (err) {
    return err instanceof ImuError ? err.code : 'not-ImuError';
  }
  return undefined;
}

describe('parseTrial', () => {
  it('reads header metadata, interleaved vectors and NaN for a missing reference', () => {
    const tr = parseTrial(TEXT, 'x');
    expect(tr.name).toBe('demo_trial');
    expect(tr.description).toBe('two rows');
    expect(tr.rateHz).toBe(100);
    expect(tr.length).toBe(2);
    expect(Array.from(tr.t)).toEqual([0, 0.01]);
    expect(Array.from(tr.gyr)).toEqual([0.1, 0.2, 0.3, 0.4, 0.5, 0.6]);
    expect(tr.acc[5]).toBeCloseTo(9.7);
    expect(tr.mag[2]).toBe(-40);
    expect(Number.isNaN(tr.quat[0])).toBe(true);
    expect(Array.from(tr.quat.subarray(4))).toEqual([1, 0, 0, 0]);
    expect(Array.from(tr.movement)).toEqual([0, 1]);
  });

  it('rejects a bad header, a bad number and a wrong field count naming the line', () => {
    expect(codeOf(() => parseTrial('t,a,b\n0,1,2\n', 'x'))).toBe('IMU_ERR_BAD_TRIAL');
    const badNum = TEXT.replace('0.4,0.5', '0.4,abc');
    expect(codeOf(() => parseTrial(badNum, 'x'))).toBe('IMU_ERR_BAD_TRIAL');
    expect(() => parseTrial(badNum, 'x', 'f.csv')).toThrow(/f\.csv:6:/);
    expect(() => parseTrial(TEXT.replace(',1,0,0,0,1', ',1,0,0,1'), 'x')).toThrow(/:6: expected 15 fields/);
    expect(codeOf(() => parseTrial(TEXT.replace('0.01,', '0.00,'), 'x'))).toBe('IMU_ERR_BAD_TRIAL');
    expect(codeOf(() => parseTrial(TEXT.replace(',0\n0.01', ',2\n0.01'), 'x'))).toBe('IMU_ERR_BAD_TRIAL');
  });
});

/** The plain reading of the format (split lines and fields, Number()), as an oracle for the byte-level parser. */
function oracleRows(text: string): number[][] {
  const lines = text.split(/\r?\n/);
  const h = lines.findIndex((l) => l.startsWith('t,'));
  return lines.slice(h + 1).filter((l) => l.length > 0).map((l) => l.split(',').map((f, c) => (c >= 10 && c < 14 && f === '' ? NaN : Number(f))));
}

describe('parseTrial byte-level reading', () => {
  it('gives every value of a bundled trial exactly as Number() on its field (plain and e-notation)', () => {
    // The first 20 000 rows (the whole file was checked once; this keeps the suite quick).
    const all = gunzipSync(readFileSync(join(__dirname, '../../data/broad/05_undisturbed_slow_rotation_with_breaks_B.csv.gz')));
    let cut = 0;
    for (let i = 0; i < 20_010; i++) cut = all.indexOf(0x0a, cut) + 1;
    const buf = all.subarray(0, cut);
    const tr = parseTrial(buf, 'x');
    const rows = oracleRows(buf.toString('utf8'));
    expect(tr.length).toBe(rows.length);
    let mismatches = 0;
    rows.forEach((r, i) => {
      const got = [tr.t[i], ...tr.gyr.subarray(3 * i, 3 * i + 3), ...tr.acc.subarray(3 * i, 3 * i + 3), ...tr.mag.subarray(3 * i, 3 * i + 3), ...tr.quat.subarray(4 * i, 4 * i + 4), tr.movement[i]];
      for (let c = 0; c < 15; c++) if (!Object.is(got[c], r[c])) mismatches++;
    });
    expect(mismatches).toBe(0);
    expect(buf.toString('utf8')).toMatch(/\de-\d/);
  });

  it('reads text and bytes alike, CRLF lines, padded fields and numbers Number() accepts', () => {
    const odd = TEXT.replace('0.01,0.4,0.5', '1e-2, 0.4 ,5E-1').replace('9.7,11', '9.70000000000000000001,11');
    const a = parseTrial(odd, 'x');
    expect(parseTrial(Buffer.from(odd), 'x')).toEqual(a);
    expect(parseTrial(odd.replace(/\n/g, '\r\n'), 'x')).toEqual(a);
    expect(Array.from(a.gyr.subarray(3))).toEqual([0.4, 0.5, 0.6]);
    expect(a.t[1]).toBe(0.01);
    expect(a.acc[5]).toBe(9.7);
  });

  it('rejects what the plain reading rejects: blank or padded-blank fields, a movement of 1.0, extra fields', () => {
    expect(() => parseTrial(TEXT.replace('0.4,0.5,', '0.4,'), 'x')).toThrow(/:6: expected 15 fields, got 14/);
    expect(() => parseTrial(TEXT.replace('0.4,0.5', ',0.5'), 'x')).toThrow(/:6: field 2 is not a number: ''/);
    expect(() => parseTrial(TEXT.replace('0.4,0.5', '  ,0.5'), 'x')).toThrow(/:6: field 2 is not a number: ' {2}'/);
    expect(() => parseTrial(TEXT.replace(',0,0,0,1\n', ',0,0,0,1.0\n'), 'x')).toThrow(/:6: movement must be 0 or 1, got '1.0'/);
    expect(() => parseTrial(TEXT.replace(',0,0,0,1\n', ',0,0,0,1,\n'), 'x')).toThrow(/:6: expected 15 fields, got 16/);
    expect(() => parseTrial(TEXT.replace(',1,0,0,0,1', ',1,,0,0,1'), 'x')).toThrow(/:6: quaternion partly missing/);
    expect(() => parseTrial(TEXT.replace(',1,0,0,0,1', ',1,0,0,Infinity,1'), 'x')).toThrow(/:6: field 14 is not a number/);
  });
});

describe('readTrial', () => {
  it('reads plain and gzip files alike and names a missing file', () => {
    const dir = mkdtempSync(join(tmpdir(), 'trial-'));
    writeFileSync(join(dir, 'a.csv'), TEXT);
    writeFileSync(join(dir, 'b.csv.gz'), gzipSync(TEXT));
    expect(readTrial(join(dir, 'a.csv'))).toEqual(readTrial(join(dir, 'b.csv.gz')));
    expect(codeOf(() => readTrial(join(dir, 'none.csv')))).toBe('IMU_ERR_FILE');
    writeFileSync(join(dir, 'c.csv.gz'), 'not gzip');
    expect(codeOf(() => readTrial(join(dir, 'c.csv.gz')))).toBe('IMU_ERR_BAD_TRIAL');
  });

  it('reads a bundled BROAD trial', () => {
    const tr = readTrial(join(__dirname, '../../data/broad/02_undisturbed_slow_rotation_B.csv.gz'));
    expect(tr.name).toBe('02_undisturbed_slow_rotation_B');
    expect(tr.rateHz).toBeCloseTo(285.714, 2);
    expect(tr.length).toBeGreaterThan(50000);
    expect(tr.movement[0]).toBe(0);
  });
});
