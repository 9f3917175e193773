/**
 * The course lab firmware's ASCII stream (/work/shared/course-lab-stream.md): one record per
 * `\n`-terminated line, space-separated, no checksum. `TextLineParserCore` turns bytes into typed
 * records synchronously (driven chunk by chunk by `StreamDemux`). Lines are
 * bounded (MAX_TEXT_LINE bytes; a longer one is dropped and counted), unknown or malformed lines
 * are counted, never thrown on.
 */
import { quatMultiply, quatNormalize, type Quat } from '../math/quat.js';
import type { Vec3 } from '../math/vec3.js';

/** Longest accepted line, bytes (the course prints < 60). */
export const MAX_TEXT_LINE = 256;

const DEG = Math.PI / 180;

/** One parsed line of the course stream. */
export type TextRecord =
  /** `QC`/`QG w x y z`: complementary / gyro-only estimate, renormalised; `q` in the course's
   *  world frame (y up), `qEnu` the same orientation in ours (see {@link courseToEnu}). */
  | { kind: 'quat'; source: 'QC' | 'QG'; q: Quat; qEnu: Quat }
  /** `EA pitch yaw roll`: accelerometer tilt, degrees as sent. */
  | { kind: 'euler'; pitchDeg: number; yawDeg: number; rollDeg: number }
  /** `GYR: x y z`: bias-removed rate, converted to rad/s, sensor frame. */
  | { kind: 'gyr'; gyr: Vec3 }
  /** `ACC: x y z`: specific force, m/s², sensor frame. */
  | { kind: 'acc'; acc: Vec3 }
  /** `FLAT gyr acc comp`: flatland roll angles, degrees. */
  | { kind: 'flat'; gyrDeg: number; accDeg: number; compDeg: number }
  /** Mode 0 lines: `nReads/sec` (1 value), `GYR_BIAS`/`GYR_VAR` (deg/s), `ACC_BIAS`/`ACC_VAR` (m/s²). */
  | { kind: 'info'; name: 'nReads/sec' | 'GYR_BIAS' | 'GYR_VAR' | 'ACC_BIAS' | 'ACC_VAR'; values: number[] }
  /** Pose-tracking firmware: `QH w x y z` (orientation from the base station), `PS x y z` (position,
   *  mm), `BS pitch roll mode` (base-station tilt, degrees, and mode 0-2 = A-C), `NP n…` (pulse
   *  counts per photodiode axis), `PD x…` (2-D photodiode positions); values as sent. */
  | { kind: 'pose'; name: PoseLineName; values: number[] }
  /** `Measuring bias` (after the `b` command, level info) or `WARNING: …` (level warn), verbatim. */
  | { kind: 'message'; text: string; level: 'info' | 'warn' };

/** Line names of the pose-tracking homework's firmware. */
export type PoseLineName = 'QH' | 'PS' | 'BS' | 'NP' | 'PD';

/** Counters of the text parser. */
export interface TextParserCounters {
  bytes: number;
  /** Complete lines seen (blank ones included). */
  lines: number;
  /** Lines parsed into records. */
  records: number;
  /** Lines with no known prefix. */
  unknown: number;
  /** Lines with a known prefix but wrong field count or non-numbers. */
  malformed: number;
  /** Lines longer than MAX_TEXT_LINE, dropped. */
  too_long: number;
}

/**
 * Course world frame (y up, x right, z toward the viewer, as three.js) → ENU, as a rotation of
 * +90° about x: y_c → z (up), z_c → −y (the viewer stands south of the screen), x_c → x.
 * The course's heading is gyro-only and arbitrary (reset to identity by `r`), so this fixes only
 * which way "course forward" points; its viewer's extra 180° about y is display-only and not
 * applied here.
 */
const COURSE_TO_ENU: Quat = [Math.SQRT1_2, Math.SQRT1_2, 0, 0];

/**
 * Course quaternion (sensor → course world, Hamilton, the MPU-9250 sensor frame as ours: its gyro
 * update is q ⊗ Δq(ω·dt) with body rates) → our sensor-to-earth ENU quaternion:
 * `q_enu = c ⊗ q_course` with `c` = R_x(+90°). A board lying flat (sensor z up) is
 * `q_course = R_x(−90°)` in the course (its z must turn onto world y) and the identity in ENU;
 * the course's identity (board upright, sensor y up) is R_x(+90°) in ENU.
 */
export function courseToEnu(q: Readonly<Quat>, out: Quat = [1, 0, 0, 0]): Quat {
  return quatNormalize(quatMultiply(COURSE_TO_ENU, q, out), out);
}

const ENU_TO_COURSE: Quat = [Math.SQRT1_2, -Math.SQRT1_2, 0, 0];

/** The inverse of {@link courseToEnu}: `q_course = c⁻¹ ⊗ q_enu`, c = R_x(+90°) (docs/course.md). */
export function enuToCourse(q: Readonly<Quat>, out: Quat = [1, 0, 0, 0]): Quat {
  return quatNormalize(quatMultiply(ENU_TO_COURSE, q, out), out);
}

// Maps: a line's first word is the board's, and 'constructor' or '__proto__' must be unknown, not a prototype member.
const INFO_NAMES = new Map<string, { name: 'nReads/sec' | 'GYR_BIAS' | 'GYR_VAR' | 'ACC_BIAS' | 'ACC_VAR'; n: number }>([
  ['nReads/sec:', { name: 'nReads/sec', n: 1 }],
  ['GYR_BIAS:', { name: 'GYR_BIAS', n: 3 }],
  ['GYR_VAR:', { name: 'GYR_VAR', n: 3 }],
  ['ACC_BIAS:', { name: 'ACC_BIAS', n: 3 }],
  ['ACC_VAR:', { name: 'ACC_VAR', n: 3 }],
]);

/** Field counts of the pose-tracking lines (NP and PD print one value per photodiode axis). */
const POSE_LINES = new Map<string, { min: number; max: number }>([
  ['QH', { min: 4, max: 4 }],
  ['PS', { min: 3, max: 3 }],
  ['BS', { min: 3, max: 3 }],
  ['NP', { min: 1, max: 16 }],
  ['PD', { min: 1, max: 16 }],
]);

/**
 * Largest magnitude accepted per kind of value; a line beyond is 'malformed' (counted, dropped), so
 * no absurd number (1e300, a quaternion no renormalisation can rescue) reaches the filters' place on
 * the page. From the stream description: ±2000 °/s and ±16 g full scale, angles from asin/atan2.
 */
const LIMITS = Object.freeze({
  /** Quaternion norm before renormalising: the firmware prints unit quaternions to 3 decimals. */
  quatNormMin: 0.5,
  quatNormMax: 2,
  /** EA and BS angles, degrees (asin ±90, atan2 ±180, with margin). */
  angleDeg: 360,
  /** FLAT roll angles, degrees: the gyro-only one integrates without wrapping (a spinning board), so only absurd is refused. */
  flatDeg: 1e6,
  /** GYR: and GYR_BIAS:, °/s: full scale ±2000 plus a bias. */
  rateDps: 4000,
  /** ACC: and ACC_BIAS:, m/s²: full scale ±16 g ≈ 157 m/s² with margin. */
  accMs2: 200,
  /** Variances, reads per second, pulse counts, positions: non-absurd magnitudes only. */
  other: 1e9,
});

function within(v: readonly number[], limit: number): boolean {
  for (const x of v) if (!(Math.abs(x) <= limit)) return false;
  return true;
}

/** A course quaternion whose norm renormalising can trust. */
function plausibleQuat(v: readonly number[]): boolean {
  const n = Math.hypot(v[0], v[1], v[2], v[3]);
  return n >= LIMITS.quatNormMin && n <= LIMITS.quatNormMax;
}

/** Limit of each mode-0 INFO line's values. */
const INFO_LIMITS = new Map<string, number>([
  ['nReads/sec', LIMITS.other],
  ['GYR_BIAS', LIMITS.rateDps],
  ['GYR_VAR', LIMITS.other],
  ['ACC_BIAS', LIMITS.accMs2],
  ['ACC_VAR', LIMITS.other],
]);

/** Parses one line (no terminator); 'unknown' or 'malformed' (also for a value beyond {@link LIMITS}) when it is not a record. */
export function parseCourseLine(line: string): TextRecord | 'unknown' | 'malformed' {
  const f = line.trim().split(/\s+/);
  const head = f[0];
  const nums = (count: number): number[] | null => {
    if (f.length !== count + 1) return null;
    const v = new Array<number>(count);
    for (let i = 0; i < count; i++) {
      const x = Number(f[i + 1]);
      if (f[i + 1] === '' || !Number.isFinite(x)) return null;
      v[i] = x;
    }
    return v;
  };
  switch (head) {
    case 'QC':
    case 'QG': {
      const v = nums(4);
      // A zero (or absurd) quaternion has no orientation to renormalise to.
      if (!v || !plausibleQuat(v)) return 'malformed';
      const q = quatNormalize([v[0], v[1], v[2], v[3]]);
      return { kind: 'quat', source: head, q, qEnu: courseToEnu(q) };
    }
    case 'EA': {
      const v = nums(3);
      return v && within(v, LIMITS.angleDeg) ? { kind: 'euler', pitchDeg: v[0], yawDeg: v[1], rollDeg: v[2] } : 'malformed';
    }
    case 'GYR:': {
      const v = nums(3);
      return v && within(v, LIMITS.rateDps) ? { kind: 'gyr', gyr: [v[0] * DEG, v[1] * DEG, v[2] * DEG] } : 'malformed';
    }
    case 'ACC:': {
      const v = nums(3);
      return v && within(v, LIMITS.accMs2) ? { kind: 'acc', acc: [v[0], v[1], v[2]] } : 'malformed';
    }
    case 'FLAT': {
      const v = nums(3);
      return v && within(v, LIMITS.flatDeg) ? { kind: 'flat', gyrDeg: v[0], accDeg: v[1], compDeg: v[2] } : 'malformed';
    }
    default: {
      const info = INFO_NAMES.get(head);
      if (info) {
        const v = nums(info.n);
        return v && within(v, INFO_LIMITS.get(info.name)!) ? { kind: 'info', name: info.name, values: v } : 'malformed';
      }
      const pose = POSE_LINES.get(head);
      if (pose) {
        const n = f.length - 1;
        const v = n >= pose.min && n <= pose.max ? nums(n) : null;
        if (v === null || !within(v, LIMITS.other)) return 'malformed';
        if (head === 'QH' && !plausibleQuat(v)) return 'malformed';
        if (head === 'BS' && !within(v, LIMITS.angleDeg)) return 'malformed';
        return { kind: 'pose', name: head as PoseLineName, values: v };
      }
      const text = line.trim();
      if (text === 'Measuring bias') return { kind: 'message', text, level: 'info' };
      if (text.startsWith('WARNING')) return { kind: 'message', text, level: 'warn' };
      return 'unknown';
    }
  }
}

/** Synchronous line splitter + parser with bounded memory. */
export class TextLineParserCore {
  readonly counters: TextParserCounters = { bytes: 0, lines: 0, records: 0, unknown: 0, malformed: 0, too_long: 0 };
  /** Called with every complete, non-blank line that fits (trimmed, understood or not); for relaying. */
  onLine: ((line: string) => void) | null = null;
  private line = '';
  private overlong = false;

  /** Feeds `chunk`; `onRecord` is called for each complete record line, in order. */
  push(chunk: Uint8Array, onRecord: (r: TextRecord) => void): void {
    this.counters.bytes += chunk.length;
    let i = 0;
    while (i < chunk.length) {
      const nl = chunk.indexOf(0x0a, i);
      const end = nl < 0 ? chunk.length : nl;
      if (!this.overlong) {
        if (this.line.length + (end - i) > MAX_TEXT_LINE) {
          this.overlong = true;
          this.line = '';
        } else this.line += latin1(chunk, i, end);
      }
      if (nl < 0) return;
      this.finishLine(onRecord);
      i = nl + 1;
    }
  }

  private finishLine(onRecord: (r: TextRecord) => void): void {
    const c = this.counters;
    c.lines++;
    if (this.overlong) {
      c.too_long++;
    } else if (this.line.trim() !== '') {
      if (this.onLine !== null) this.onLine(this.line.trim());
      const r = parseCourseLine(this.line);
      if (r === 'unknown') c.unknown++;
      else if (r === 'malformed') c.malformed++;
      else {
        c.records++;
        onRecord(r);
      }
    }
    this.line = '';
    this.overlong = false;
  }
}

function latin1(b: Uint8Array, start: number, end: number): string {
  let s = '';
  for (let i = start; i < end; i++) s += String.fromCharCode(b[i]);
  return s;
}
