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

/** Reads a trial from a `.csv` or `.csv.gz` file; throws `IMU_ERR_FILE` if unreadable, `IMU_ERR_BAD_TRIAL` if malformed. */
export function readTrial(path: string): Trial {
  let buf: Buffer;
  try {
    buf = readFileSync(path);
  } catch (err) {
    throw new ImuError('IMU_ERR_FILE', `cannot read trial '${path}': ${(err as Error).message}`, { path });
  }
  if (path.endsWith('.gz')) {
    try {
      buf = gunzipSync(buf);
    } catch (err) {
      throw new ImuError('IMU_ERR_BAD_TRIAL', `${path}: not valid gzip: ${(err as Error).message}`, { path });
    }
  }
  const name = basename(path).replace(/\.gz$/, '').replace(/\.csv$/, '');
  return parseTrial(buf.toString('utf8'), name, path);
}

function bad(file: string, line: number, msg: string): ImuError {
  return new ImuError('IMU_ERR_BAD_TRIAL', `${file}:${line}: ${msg}`, { file, line });
}

/** Parses trial CSV text; `name` is used unless the header names the trial; `file` names the source in errors. */
export function parseTrial(text: string, name: string, file: string = name): Trial {
  const lines = text.split(/\r?\n/);
  let description = '';
  let rateHz = NaN;
  let i = 0;
  for (; i < lines.length && lines[i].startsWith('#'); i++) {
    const m = /^#\s*([a-z_]+)\s*:\s*(.*)$/i.exec(lines[i]);
    if (!m) continue;
    const key = m[1].toLowerCase();
    if (key === 'trial') name = m[2].trim();
    else if (key === 'description') description = m[2].trim();
    else if (key === 'sampling_rate_hz') rateHz = Number(m[2]);
  }
  if (i >= lines.length || lines[i].trim() !== HEADER) {
    throw bad(file, i + 1, `expected header '${HEADER}'`);
  }
  const headerLine = i;
  let n = 0;
  for (let j = headerLine + 1; j < lines.length; j++) if (lines[j].length > 0) n++;
  const t = new Float64Array(n);
  const gyr = new Float64Array(3 * n);
  const acc = new Float64Array(3 * n);
  const mag = new Float64Array(3 * n);
  const quat = new Float64Array(4 * n);
  const movement = new Uint8Array(n);
  let k = 0;
  for (let j = headerLine + 1; j < lines.length; j++) {
    const line = lines[j];
    if (line.length === 0) continue;
    const f = line.split(',');
    if (f.length !== COLUMNS) throw bad(file, j + 1, `expected ${COLUMNS} fields, got ${f.length}`);
    const num = (c: number): number => {
      const v = Number(f[c]);
      if (f[c].trim() === '' || !Number.isFinite(v)) throw bad(file, j + 1, `field ${c + 1} is not a number: '${f[c]}'`);
      return v;
    };
    t[k] = num(0);
    if (k > 0 && !(t[k] > t[k - 1])) throw bad(file, j + 1, `time does not increase (${t[k - 1]} → ${t[k]})`);
    for (let c = 0; c < 3; c++) {
      gyr[3 * k + c] = num(1 + c);
      acc[3 * k + c] = num(4 + c);
      mag[3 * k + c] = num(7 + c);
    }
    const missing = f[10].trim() === '';
    for (let c = 0; c < 4; c++) {
      if (missing !== (f[10 + c].trim() === '')) throw bad(file, j + 1, 'quaternion partly missing');
      quat[4 * k + c] = missing ? NaN : num(10 + c);
    }
    const mv = f[14].trim();
    if (mv !== '0' && mv !== '1') throw bad(file, j + 1, `movement must be 0 or 1, got '${f[14]}'`);
    movement[k] = mv === '1' ? 1 : 0;
    k++;
  }
  if (n < 2) throw bad(file, headerLine + 2, 'a trial needs at least two samples');
  if (!(rateHz > 0)) rateHz = (n - 1) / (t[n - 1] - t[0]);
  return { name, description, rateHz, length: n, t, gyr, acc, mag, quat, movement };
}
