import { describe, it, expect } from 'vitest';
import { mkdtempSync, writeFileSync } from 'node:fs';
import { gzipSync } from 'node:zlib';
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
