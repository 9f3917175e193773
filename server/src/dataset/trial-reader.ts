/** Reads a bundled BROAD trial (gzip'd or plain CSV, format in data/broad/README.md) into typed arrays. */
import { readFileSync } from 'node:fs';
import { gunzipSync } from 'node:zlib';
import { basename } from 'node:path';
import { ImuError } from '../errors.js';

/** One trial: IMU samples (SI, sensor frame) and the optical reference (sensor-to-earth, ENU). */
export interface Trial {
  /** Trial name, e.g. `02_undisturbed_slow_rotation_B`. */
  name: string;
  /** Free-text description from the file header ('' if none). */
  description: string;
  /** Nominal sampling rate, Hz (from the header, else from the timestamps). */
  rateHz: number;
  /** Number of samples. */
  length: number;
  /** Timestamps, s. */
  t: Float64Array;
  /** Angular rate, rad/s, 3·n interleaved. */
  gyr: Float64Array;
  /** Specific force, m/s², 3·n interleaved. */
  acc: Float64Array;
  /** Magnetic field, µT, 3·n interleaved. */
  mag: Float64Array;
  /** Reference orientation `[w,x,y,z]`, 4·n, NaN where the reference is missing. */
  quat: Float64Array;
  /** 1 where errors are scored, 0 in rest phases. */
  movement: Uint8Array;
}

const HEADER = 't,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z,quat_w,quat_x,quat_y,quat_z,movement';
const COLUMNS = 15;

/** Reads a trial from a CSV file, gzip-compressed or not (told by its first bytes); throws `IMU_ERR_FILE` if unreadable, `IMU_ERR_BAD_TRIAL` if malformed. */
export function readTrial(path: string): Trial {
  let buf: Buffer;
  try {
    buf = readFileSync(path);
  } catch (err) {
    throw new ImuError('IMU_ERR_FILE', `cannot read trial '${path}': ${(err as Error).message}`, { path });
  }
  if (buf.length >= 2 && buf[0] === 0x1f && buf[1] === 0x8b) {
    try {
      buf = gunzipSync(buf, { chunkSize: gunzipChunk(buf) });
    } catch (err) {
      throw new ImuError('IMU_ERR_BAD_TRIAL', `${path}: not valid gzip: ${(err as Error).message}`, { path });
    }
  }
  const name = basename(path).replace(/\.gz$/, '').replace(/\.csv$/, '');
  return parseTrial(buf, name, path);
}

/** Largest output chunk asked of zlib, bytes (a bound on what a corrupt size field can make us allocate). */
const MAX_GUNZIP_CHUNK = 256 * 1024 * 1024;

/**
 * Output chunk for gunzipping `gz` in one piece: the size its trailer gives (ISIZE, the last
 * member's size mod 2^32, so only a hint; zlib adds chunks if it is short), which saves zlib's
 * concatenation of many small chunks, a third of the time of a trial's gunzip.
 */
function gunzipChunk(gz: Uint8Array): number {
  const n = gz.length;
  const isize = n >= 18 ? (gz[n - 4] | (gz[n - 3] << 8) | (gz[n - 2] << 16) | (gz[n - 1] << 24)) >>> 0 : 0;
  return Math.min(MAX_GUNZIP_CHUNK, Math.max(64 * 1024, isize + 1));
}

function bad(file: string, line: number, msg: string): ImuError {
  return new ImuError('IMU_ERR_BAD_TRIAL', `${file}:${line}: ${msg}`, { file, line });
}

const NL = 0x0a;
const CR = 0x0d;
const COMMA = 0x2c;

/**
 * Parses trial CSV (text, or its UTF-8 bytes); `name` is used unless the header names the trial;
 * `file` names the source in errors. Every value is what `Number(field)` gives, bit for bit: the
 * rows are read byte by byte ({@link scanRows}, no string per line or field) and only a row off
 * that path is read as text ({@link slowRow}).
 */
export function parseTrial(input: string | Uint8Array, name: string, file: string = name): Trial {
  const b = typeof input === 'string' ? Buffer.from(input, 'utf8') : Buffer.from(input.buffer, input.byteOffset, input.byteLength);
  const text = (s: number, e: number): string => b.toString('utf8', s, e);
  // Lines are split at \n, a \r before it dropped (as split(/\r?\n/) does).
  const lineEnd = (s: number): number => {
    const nl = b.indexOf(NL, s);
    return nl < 0 ? b.length : nl;
  };
  const contentEnd = (s: number, e: number): number => (e > s && b[e - 1] === CR && e < b.length ? e - 1 : e);
  let description = '';
  let rateHz = NaN;
  let pos = 0;
  let lineNo = 1;
  let header = '';
  for (;;) {
    const e = lineEnd(pos);
    const line = text(pos, contentEnd(pos, e));
    if (!line.startsWith('#')) {
      header = line;
      break;
    }
    const m = /^#\s*([a-z_]+)\s*:\s*(.*)$/i.exec(line);
    if (m) {
      const key = m[1].toLowerCase();
      if (key === 'trial') name = m[2].trim();
      else if (key === 'description') description = m[2].trim();
      else if (key === 'sampling_rate_hz') rateHz = Number(m[2]);
    }
    if (e >= b.length) {
      header = '';
      lineNo++;
      break;
    }
    pos = e + 1;
    lineNo++;
  }
  if (header.trim() !== HEADER) throw bad(file, lineNo, `expected header '${HEADER}'`);
  const headerLine = lineNo;
  const dataStart = Math.min(b.length, lineEnd(pos) + 1);
  // Rows up to the last newline are scanned without bounds checks: that newline stops every scan.
  const lastNl = b.lastIndexOf(NL);
  const stop = lastNl < dataStart ? dataStart : lastNl + 1;
  // Capacity from the size (a BROAD row is ~140 bytes), doubled when short, trimmed at the end.
  let out = sink(Math.max(16, Math.ceil((b.length - dataStart) / ROW_BYTES_GUESS)));
  const u8 = new Uint8Array(b.buffer, b.byteOffset, b.byteLength);
  const row = new Float64Array(COLUMNS);
  pos = dataStart;
  lineNo = headerLine + 1;
  while (pos < b.length) {
    if (out.k === out.t.length) out = grown(out);
    if (pos < stop) {
      const k0 = out.k;
      const next = scanRows(u8, pos, stop, out);
      lineNo += out.k - k0;
      if (out.k > k0) checkTime(out.t, k0, out.k, file, lineNo - (out.k - k0));
      pos = next;
      if (pos >= b.length) break;
      if (out.k === out.t.length) continue;
    }
    // A row the scanner left (blank, padded, `+`/`Infinity`, malformed, or the unterminated last line): as text.
    const nl = lineEnd(pos);
    const le = contentEnd(pos, nl);
    if (le > pos) {
      slowRow(text(pos, le), row, file, lineNo);
      const k = out.k;
      if (k > 0 && !(row[0] > out.t[k - 1])) throw bad(file, lineNo, `time does not increase (${out.t[k - 1]} → ${row[0]})`);
      store(out, row);
    }
    pos = nl + 1;
    lineNo++;
  }
  const n = out.k;
  if (n < 2) throw bad(file, headerLine + 1, 'a trial needs at least two samples');
  // Views when the room left is small (the size guess overshoots by a few %), saving a copy of every array; a copy when it is not.
  const copy = n < out.t.length * 0.8;
  const fit = <T extends Float64Array | Uint8Array>(a: T, w: number): T => (n === out.t.length ? a : copy ? (a.slice(0, w * n) as T) : (a.subarray(0, w * n) as T));
  const t = fit(out.t, 1);
  if (!(rateHz > 0)) rateHz = (n - 1) / (t[n - 1] - t[0]);
  return { name, description, rateHz, length: n, t, gyr: fit(out.gyr, 3), acc: fit(out.acc, 3), mag: fit(out.mag, 3), quat: fit(out.quat, 4), movement: fit(out.movement, 1) };
}

/** The trial's arrays being filled; `k` rows so far. */
type RowSink = Pick<Trial, 't' | 'gyr' | 'acc' | 'mag' | 'quat' | 'movement'> & { k: number };

/** Bytes per row assumed for the first capacity. */
const ROW_BYTES_GUESS = 128;

/** An empty sink with room for `cap` rows. */
function sink(cap: number): RowSink {
  return { t: new Float64Array(cap), gyr: new Float64Array(3 * cap), acc: new Float64Array(3 * cap), mag: new Float64Array(3 * cap), quat: new Float64Array(4 * cap), movement: new Uint8Array(cap), k: 0 };
}

/** `out`'s rows in a sink of twice the room. */
function grown(out: RowSink): RowSink {
  const r = sink(2 * out.t.length);
  r.t.set(out.t);
  r.gyr.set(out.gyr);
  r.acc.set(out.acc);
  r.mag.set(out.mag);
  r.quat.set(out.quat);
  r.movement.set(out.movement);
  r.k = out.k;
  return r;
}

/** Appends the 15 values of `row` as row `out.k` (room for it checked by the caller). */
function store(out: RowSink, row: Float64Array): void {
  const k = out.k;
  out.t[k] = row[0];
  const k3 = 3 * k;
  for (let c = 0; c < 3; c++) {
    out.gyr[k3 + c] = row[1 + c];
    out.acc[k3 + c] = row[4 + c];
    out.mag[k3 + c] = row[7 + c];
  }
  const k4 = 4 * k;
  for (let c = 0; c < 4; c++) out.quat[k4 + c] = row[10 + c];
  out.movement[k] = row[14];
  out.k = k + 1;
}

/** Throws naming the line when `t[from, to)` (rows on consecutive lines from `firstLine`, after `t[from - 1]`) does not strictly increase. */
function checkTime(t: Float64Array, from: number, to: number, file: string, firstLine: number): void {
  for (let k = Math.max(1, from); k < to; k++) {
    if (!(t[k] > t[k - 1])) throw bad(file, firstLine + (k - from), `time does not increase (${t[k - 1]} → ${t[k]})`);
  }
}

const POW10 = Array.from({ length: 23 }, (_, i) => Number(`1e${i}`));
const MAX_EXACT = 2 ** 53;
const MINUS = 0x2d;
const PLUS = 0x2b;
const DOT = 0x2e;

/**
 * Reads rows from `start` while each is the common case, straight into `out`, and returns where it
 * stopped: at `stop` (`b[stop - 1]` is `\n`, so no scan needs a bounds check), when `out` is full, or at
 * the start of the first other row. The common row: 15 fields of `[+-]digits[.digits][(e|E)[+-]digits]`, the
 * quaternion all given or all empty, movement `0` or `1`, then `\n` or `\r\n`. A mantissa below
 * 2^53 scaled by at most 10^22 is one correctly rounded operation (Clinger 1990), so the value is
 * `Number()`'s bit for bit; any other number in the row (more digits, a larger exponent) is read by
 * `Number()` on its bytes.
 */
function scanRows(b: Uint8Array, start: number, stop: number, out: RowSink): number {
  let pos = start;
  const { t, gyr, acc, mag, quat, movement } = out;
  const cap = t.length;
  let k = out.k;
  // Each value goes straight to its array at row k; a row given up on is left there, to be overwritten.
  rows: while (pos < stop && k < cap) {
    let i = pos;
    const k3 = 3 * k;
    const k4 = 4 * k;
    for (let c = 0; c < COLUMNS - 1; c++) {
      // An empty quaternion field is NaN, stored where a value would be: the stores then run in the
      // first row whatever it holds (a store first reached later has no type feedback in the loop
      // compiled by then, and deoptimised the scan on the first row with a reference).
      let v = NaN;
      let ch = b[i];
      value: {
        if (ch === COMMA && c >= 10) break value;
        const from = i;
        let neg = false;
        if (ch === MINUS || ch === PLUS) {
          neg = ch === MINUS;
          ch = b[++i];
        }
        const intStart = i;
        let m = 0;
        let d = ch - 0x30;
        while (d >>> 0 < 10) {
          m = m * 10 + d;
          d = b[++i] - 0x30;
        }
        let digits = i - intStart;
        let e = 0;
        if (d === DOT - 0x30) {
          const fracStart = ++i;
          // Three digits a step (the fraction is most of a field's digits): a third of the loop's
          // overhead per byte. While m < 2^53 every step is exact, so m is the same as digit by digit.
          for (;;) {
            d = b[i] - 0x30;
            if (d >>> 0 >= 10) break;
            const d2 = b[i + 1] - 0x30;
            if (d2 >>> 0 >= 10) {
              m = m * 10 + d;
              i++;
              d = d2;
              break;
            }
            const d3 = b[i + 2] - 0x30;
            if (d3 >>> 0 >= 10) {
              m = m * 100 + (d * 10 + d2);
              i += 2;
              d = d3;
              break;
            }
            m = m * 1000 + (d * 100 + d2 * 10 + d3);
            i += 3;
          }
          e = fracStart - i;
          digits -= e;
        }
        if (digits === 0) break rows;
        // `d` is b[i] − 0x30 here, the byte that ended the digits.
        let end = d + 0x30;
        if ((end | 0x20) === 0x65) {
          let x = b[++i];
          let expNeg = false;
          if (x === MINUS || x === PLUS) {
            expNeg = x === MINUS;
            x = b[++i];
          }
          let p = 0;
          d = x - 0x30;
          if (d >>> 0 >= 10) break rows;
          while (d >>> 0 < 10) {
            if (p < 100000) p = p * 10 + d;
            d = b[++i] - 0x30;
          }
          e += expNeg ? -p : p;
          end = b[i];
        }
        if (end !== COMMA) break rows;
        if (m < MAX_EXACT && e >= -22 && e <= 22) v = e === 0 ? m : e > 0 ? m * POW10[e] : m / POW10[-e];
        else {
          // Off the exact path (e.g. 1.3e-19): Number() on the field's bytes (all ASCII here).
          v = Number(String.fromCharCode.apply(null, b.subarray(from, i) as unknown as number[]));
          if (!Number.isFinite(v)) break rows;
          neg = false;
        }
        if (neg) v = -v;
      }
      if (c === 0) t[k] = v;
      else if (c < 4) gyr[k3 + c - 1] = v;
      else if (c < 7) acc[k3 + c - 4] = v;
      else if (c < 10) mag[k3 + c - 7] = v;
      else quat[k4 + c - 10] = v;
      i++;
    }
    const q = quat[k4] !== quat[k4];
    if (q !== (quat[k4 + 1] !== quat[k4 + 1]) || q !== (quat[k4 + 2] !== quat[k4 + 2]) || q !== (quat[k4 + 3] !== quat[k4 + 3])) break;
    // One comparison for `0` and `1`, so that it has run before the first `1` (see above).
    const mv = b[i] - 0x30;
    if (mv >>> 0 > 1) break;
    let nl = i + 1;
    if (b[nl] === CR) nl++;
    if (b[nl] !== NL) break;
    movement[k] = mv;
    // Stored per row, not once after the loop: code after a long loop has no type feedback when the
    // loop is compiled (on-stack replacement), and reaching it would deoptimise the scan every trial.
    out.k = ++k;
    pos = nl + 1;
  }
  return pos;
}

/** Any other row, field by field as text with `Number()`: gives the row or the error naming the line. */
function slowRow(line: string, row: Float64Array, file: string, lineNo: number): void {
  const f = line.split(',');
  if (f.length !== COLUMNS) throw bad(file, lineNo, `expected ${COLUMNS} fields, got ${f.length}`);
  const num = (c: number): number => {
    const v = Number(f[c]);
    if (f[c].trim() === '' || !Number.isFinite(v)) throw bad(file, lineNo, `field ${c + 1} is not a number: '${f[c]}'`);
    return v;
  };
  for (let c = 0; c < 10; c++) row[c] = num(c);
  const missing = f[10].trim() === '';
  for (let c = 0; c < 4; c++) {
    if (missing !== (f[10 + c].trim() === '')) throw bad(file, lineNo, 'quaternion partly missing');
    row[10 + c] = missing ? NaN : num(10 + c);
  }
  const mv = f[14].trim();
  if (mv !== '0' && mv !== '1') throw bad(file, lineNo, `movement must be 0 or 1, got '${f[14]}'`);
  row[14] = mv === '1' ? 1 : 0;
}
