import { describe, it, expect } from 'vitest';
import fc from 'fast-check';
import { createHash } from 'node:crypto';
import { mkdtempSync, readdirSync, readFileSync, writeFileSync } from 'node:fs';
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

/**
 * The plain reading of the format, as an oracle for the byte-level parser: lines split at \n with
 * a \r before it dropped, blank lines skipped, fields split at commas and read with Number() (a
 * blank or non-finite number is an error), the quaternion all empty (NaN) or all given, movement
 * '0' or '1' after trimming, time strictly increasing. Returns the rows or the error message.
 */
function oracle(text: string): number[][] | string {
  const lines = text.split('\n').map((l, i, all) => (i < all.length - 1 && l.endsWith('\r') ? l.slice(0, -1) : l));
  const h = lines.findIndex((l) => !l.startsWith('#'));
  const rows: number[][] = [];
  for (let i = h + 1; i < lines.length; i++) {
    const l = lines[i];
    if (l.length === 0) continue;
    const at = `:${i + 1}: `;
    const f = l.split(',');
    if (f.length !== 15) return `${at}expected 15 fields, got ${f.length}`;
    const num = (c: number): number | string => {
      const v = Number(f[c]);
      return f[c].trim() === '' || !Number.isFinite(v) ? `${at}field ${c + 1} is not a number: '${f[c]}'` : v;
    };
    const r: number[] = [];
    for (let c = 0; c < 10; c++) {
      const v = num(c);
      if (typeof v === 'string') return v;
      r.push(v);
    }
    const missing = f[10].trim() === '';
    for (let c = 10; c < 14; c++) {
      if (missing !== (f[c].trim() === '')) return `${at}quaternion partly missing`;
      const v = missing ? NaN : num(c);
      if (typeof v === 'string') return v;
      r.push(v);
    }
    const mv = f[14].trim();
    if (mv !== '0' && mv !== '1') return `${at}movement must be 0 or 1, got '${f[14]}'`;
    r.push(Number(mv));
    if (rows.length > 0 && !(r[0] > rows[rows.length - 1][0])) return `${at}time does not increase`;
    rows.push(r);
  }
  return rows;
}

/** parseTrial's rows, or its error message. */
function parsedRows(input: string | Uint8Array): number[][] | string {
  let tr;
  try {
    tr = parseTrial(input, 'x');
  } catch (err) {
    return (err as Error).message;
  }
  return Array.from({ length: tr.length }, (_, i) => [tr.t[i], ...tr.gyr.subarray(3 * i, 3 * i + 3), ...tr.acc.subarray(3 * i, 3 * i + 3), ...tr.mag.subarray(3 * i, 3 * i + 3), ...tr.quat.subarray(4 * i, 4 * i + 4), tr.movement[i]]);
}

/** The parser agrees with the oracle: the same rows bit for bit (Object.is: -0 and NaN too), or an error naming the same line and reason. */
function agrees(text: string): boolean {
  const want = oracle(text);
  const got = parsedRows(text);
  if (typeof want === 'string' || typeof got === 'string') {
    if (typeof want !== 'string' || typeof got !== 'string') return Array.isArray(want) && want.length < 2 && typeof got === 'string' && got.includes('at least two samples');
    return got.includes(want);
  }
  return got.length === want.length && got.every((r, i) => r.every((v, c) => Object.is(v, want[i][c])));
}

const BUNDLED = join(__dirname, '../../data/broad');

/** sha256 (first 16 hex digits) of the arrays, samples and rate of each bundled trial as the previous, string-splitting parser read them. */
const BUNDLED_AS_BEFORE: Record<string, [string, number, number]> = {
  '02_undisturbed_slow_rotation_B': ['1506b68f08770834', 53240, 285.71428571],
  '05_undisturbed_slow_rotation_with_breaks_B': ['b079a619f3dfd865', 59212, 285.71428571],
  '07_undisturbed_fast_rotation_B': ['6b9f43ec28ea7d3e', 52518, 285.71428571],
  '11_undisturbed_slow_translation_B': ['8b82b580d4fdcd3d', 54214, 285.71428571],
  '16_undisturbed_fast_translation_B': ['81a431e5913d6a44', 53392, 285.71428571],
  '21_undisturbed_fast_combined': ['c5153a0372147b9e', 53612, 285.71428571],
  '25_disturbed_tapping_B': ['bd54556893de7eb5', 56494, 285.71428571],
  '27_disturbed_phone_vibration_B': ['1ace0d3f45be415e', 54952, 285.71428571],
  '30_disturbed_stationary_magnet_C': ['3bbe1ed78246c629', 50059, 285.71428571],
  '33_disturbed_attached_magnet_2cm': ['7e906a63da012fbf', 48279, 285.71428571],
};

describe('parseTrial byte-level reading', () => {
  it('reads every bundled trial exactly as before (all ten, every array bit for bit)', () => {
    const files = readdirSync(BUNDLED).filter((f) => f.endsWith('.csv.gz')).sort();
    expect(files.length).toBe(10);
    for (const f of files) {
      const tr = readTrial(join(BUNDLED, f));
      const h = createHash('sha256');
      for (const a of [tr.t, tr.gyr, tr.acc, tr.mag, tr.quat, tr.movement]) h.update(new Uint8Array(a.buffer, a.byteOffset, a.byteLength));
      expect([h.digest('hex').slice(0, 16), tr.length, tr.rateHz], f).toEqual(BUNDLED_AS_BEFORE[tr.name]);
    }
  });

  it('gives every value of a bundled trial exactly as Number() on its field (plain, e-notation, empty quaternions)', () => {
    // The first 20 000 rows of one trial against the oracle (the hashes above cover the rest).
    const all = gunzipSync(readFileSync(join(BUNDLED, '05_undisturbed_slow_rotation_with_breaks_B.csv.gz')));
    let cut = 0;
    for (let i = 0; i < 20_010; i++) cut = all.indexOf(0x0a, cut) + 1;
    const buf = all.subarray(0, cut);
    const text = buf.toString('utf8');
    // What the BROAD files hold: e-notation beyond the exact range (1e-19) and NaN as empty quaternion fields.
    expect(text).toMatch(/\de-19,/);
    expect(text).toMatch(/,,,,[01]\n/);
    expect(text).not.toMatch(/nan/i);
    expect(agrees(text)).toBe(true);
    expect(parseTrial(buf, 'x')).toEqual(parseTrial(text, 'x'));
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

  it('reads signs, exponents and digit runs (fractions of every length the scanner steps through) as Number() does, on and off the exact fast path', () => {
    const fields = ['-0', '+0', '-0.0', '+5', '5.', '.5', '-.5', '007', '1e3', '1E-3', '1e+3', '-3.913601e-19', '1.3e-19', '4e22', '4e23', '1e-22', '1e-23', '9007199254740991', '9007199254740993', '0.30000000000000004', '12345678901234567890', '1e-400', '0e999', '0x10', '0b11', '  7', '7\t', '0.1', '0.12', '0.123', '0.1234', '-0.12345', '1.123456', '0.1234567e-3', '2.'];
    for (const f of fields) {
      const text = TEXT.replace('0.4,0.5,0.6', `0.4,${f},0.6`);
      expect(agrees(text), f).toBe(true);
      expect(Object.is(parseTrial(text, 'x').gyr[4], Number(f)), f).toBe(true);
    }
  });

  it('agrees with the oracle on random doubles in every notation, in any column', () => {
    fc.assert(
      fc.property(fc.double({ noNaN: true, noDefaultInfinity: true }), fc.integer({ min: 0, max: 16 }), fc.integer({ min: 1, max: 13 }), (x, digits, col) => {
        const cell = [String(x), x.toFixed(Math.min(digits, 12)), x.toExponential(digits), x.toPrecision(digits + 1)];
        return cell.every((v) => {
          const f = TEXT.split('\n');
          const r = f[5].split(',');
          r[col] = v;
          if (col >= 10) for (let c = 10; c < 14; c++) if (r[c] === '') r[c] = '0';
          f[5] = r.join(',');
          return agrees(f.join('\n'));
        });
      }),
      { numRuns: 2000 },
    );
  });

  it('agrees with the oracle on random rows: blank lines, CRLF, empty quaternions, a missing final newline, malformed fields', () => {
    const num = fc.oneof(
      fc.double({ noNaN: true, noDefaultInfinity: true, min: -1e6, max: 1e6 }).map(String),
      fc.tuple(fc.constantFrom('', '-', '+'), fc.stringMatching(/^[0-9]{0,12}$/), fc.constantFrom('', '.'), fc.stringMatching(/^[0-9]{0,12}$/), fc.constantFrom('', 'e', 'E', 'e-', 'e+', 'E-'), fc.stringMatching(/^[0-9]{0,3}$/)).map((p) => p.join('')),
      fc.constantFrom('', ' ', 'abc', 'Infinity', '-', '.', 'NaN', '1.2.3'),
    );
    const row = fc.tuple(fc.array(num, { minLength: 10, maxLength: 10 }), fc.oneof(fc.constant(['', '', '', '']), fc.array(num, { minLength: 4, maxLength: 4 })), fc.constantFrom('0', '1', ' 1', '2', '', '1.0'), fc.integer({ min: 0, max: 40 }));
    fc.assert(
      fc.property(fc.array(row, { minLength: 0, maxLength: 8 }), fc.constantFrom('\n', '\r\n'), fc.boolean(), (rows, eol, finalEol) => {
        // Increasing times in front so that the time rule is met unless a field breaks it.
        const lines = rows.map(([v, q, mv, blank], i) => (blank === 0 ? '' : [String(i * 0.01), ...v.slice(1), ...q, mv].join(',')));
        const text = ['# trial: r', HEADER, ...lines].join(eol) + (finalEol ? eol : '');
        return agrees(text);
      }),
      { numRuns: 3000 },
    );
  });

  it('grows past its first guess of the row count (rows far shorter than BROAD\'s)', () => {
    const rows = Array.from({ length: 3000 }, (_, i) => `${i},0,0,0,0,0,9,1,2,3,,,,,${i % 2}`);
    const text = [HEADER, ...rows].join('\n');
    expect(agrees(text)).toBe(true);
    const tr = parseTrial(text, 'x');
    expect([tr.length, tr.t[2999], tr.t.length, tr.quat.length]).toEqual([3000, 2999, 3000, 12000]);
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

  it('reads an unterminated last line and names a truncated one', () => {
    const three = `${TEXT}0.02,0.7,0.8,0.9,0,0,9.8,12,22,-42,1,0,0,0,1`;
    const tr = parseTrial(three, 'x');
    expect(tr.length).toBe(3);
    expect(tr.t[2]).toBe(0.02);
    expect(agrees(three)).toBe(true);
    // A file cut off inside its last row: an error naming that line, as for any short row.
    for (const cut of ['0.02,0.7,0.8', '0.02,0.7,0.8,0.9,0,0,9.8,12,22,-42,1,0,0,0,', '0.02,0.7,0.8,0.9,0,0,9.8,12,22,-42,1,0,0,0', '0.02,0.7,0.8,0.9,0,0,9.8,12,22,-42,1,0,0,0,1\r']) {
      expect(agrees(TEXT + cut), cut).toBe(true);
    }
    expect(() => parseTrial(`${TEXT}0.02,0.7,0.8`, 'x', 'cut.csv')).toThrow(/cut\.csv:7: expected 15 fields, got 3/);
  });

  it('takes header variants: CRLF, trailing blanks, metadata keys in any case, no metadata, no rows after the header', () => {
    const body = TEXT.split('\n').slice(3).join('\n');
    expect(parseTrial(TEXT.replace(/\n/g, '\r\n'), 'x')).toEqual(parseTrial(TEXT, 'x'));
    expect(parseTrial(TEXT.replace(`${HEADER}\n`, `${HEADER}  \n`), 'x')).toEqual(parseTrial(TEXT, 'x'));
    const meta = parseTrial(TEXT.replace('# sampling_rate_hz: 100', '#Sampling_Rate_Hz :250').replace('# trial: demo_trial', '#   TRIAL:   other  '), 'x');
    expect([meta.name, meta.rateHz]).toEqual(['other', 250]);
    const bare = parseTrial(body, 'fallback');
    expect([bare.name, bare.description, bare.rateHz]).toEqual(['fallback', '', 100]);
    expect(() => parseTrial(`# trial: t\n${HEADER}`, 'x')).toThrow(/:3: a trial needs at least two samples/);
    expect(() => parseTrial('# trial: t\n', 'x')).toThrow(/expected header/);
    expect(() => parseTrial(body.replace('quat_z,movement', 'quat_z,moved'), 'x')).toThrow(/:1: expected header/);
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
