/** The BROAD benchmark's orientation error metric (data/broad/README.md): RMS of total, heading and inclination errors. */
import { clampUnit } from '../math/quat.js';
import type { Trial } from './trial-reader.js';

/** RMS errors in degrees over the scored rows of one trial (or a mean over trials). */
export interface ErrorScore {
  /** RMS of the total rotation error, deg. */
  total_deg: number;
  /** RMS of the heading (rotation about earth up) error, deg. */
  heading_deg: number;
  /** RMS of the inclination (tilt) error, deg. */
  inclination_deg: number;
  /** Number of scored rows. */
  n: number;
  /** Constant heading offset removed before scoring (6D), deg; 0 for 9D. */
  headingOffset_deg: number;
}

const DEG = 180 / Math.PI;

/**
 * Scores estimates `est` (4·n) against the reference `ref` (4·n, NaN = missing) on rows where
 * `mask` is 1. With `sixD`, one constant heading offset (circular mean) is removed first.
 */
export function scoreQuats(
  est: Float64Array,
  ref: Float64Array,
  mask: Uint8Array,
  opts: { sixD: boolean },
): ErrorScore {
  const n = mask.length;
  if (est.length < 4 * n || ref.length < 4 * n) throw new RangeError('scoreQuats: est and ref need 4 values per mask row');
  const r = sums;
  // Pass 1 (6D only): circular mean of the signed heading error.
  let offset = 0;
  if (opts.sixD) {
    sumHeadingVectors(est, ref, mask, n, r);
    offset = r[0] === 0 && r[1] === 0 ? 0 : Math.atan2(r[0], r[1]);
  }
  sumSquaredErrors(est, ref, mask, n, offset, r);
  const count = r[3];
  const rms = (v: number): number => (count > 0 ? Math.sqrt(v / count) * DEG : NaN);
  return {
    total_deg: rms(r[0]),
    heading_deg: rms(r[1]),
    inclination_deg: rms(r[2]),
    n: count,
    headingOffset_deg: offset * DEG,
  };
}

/**
 * The loops' results: each loop is a function of its own that stores its sums here on every row.
 * A loop runs long enough to be compiled while it runs (on the stack), and code after it had no
 * type feedback then, which deoptimised the scoring at the end of every trial.
 */
const sums = new Float64Array(4);

/** Sums of sin and cos of the signed heading error over the scored rows, into `r[0]`, `r[1]`. */
function sumHeadingVectors(est: Float64Array, ref: Float64Array, mask: Uint8Array, n: number, r: Float64Array): void {
  let s = 0;
  let c = 0;
  r[0] = s;
  r[1] = c;
  for (let i = 0; i < n; i++) {
    const e = errorQuat(est, ref, mask, i);
    if (e !== null) {
      const h = 2 * Math.atan2(e[3], e[0]); // e[0] ≥ 0, so h ∈ (−π, π]
      s += Math.sin(h);
      c += Math.cos(h);
    }
    r[0] = s;
    r[1] = c;
  }
}

/** Sums of squared total, heading and inclination errors (rad²) after removing heading `offset`, and their count, into `r[0..3]`. */
function sumSquaredErrors(est: Float64Array, ref: Float64Array, mask: Uint8Array, n: number, offset: number, r: Float64Array): void {
  // Removing heading offset δ from est: e' = Rz(−δ) ⊗ e.
  const cw = Math.cos(offset / 2);
  const sz = -Math.sin(offset / 2);
  let sumT = 0;
  let sumH = 0;
  let sumI = 0;
  let count = 0;
  r.fill(0);
  for (let i = 0; i < n; i++) {
    const e = errorQuat(est, ref, mask, i);
    if (e !== null) {
      const w = cw * e[0] - sz * e[3];
      const z = cw * e[3] + sz * e[0];
      const total = 2 * Math.acos(clampUnit(Math.abs(w)));
      const heading = 2 * Math.atan2(Math.abs(z), Math.abs(w));
      const incl = 2 * Math.acos(clampUnit(Math.sqrt(w * w + z * z)));
      sumT += total * total;
      sumH += heading * heading;
      sumI += incl * incl;
      count++;
    }
    r[0] = sumT;
    r[1] = sumH;
    r[2] = sumI;
    r[3] = count;
  }
}

const scratch: [number, number, number, number] = [1, 0, 0, 0];

/** Unit `est_i ⊗ ref_i⁻¹` with w ≥ 0, or null when row i is not scored or lacks a valid reference/estimate. */
function errorQuat(est: Float64Array, ref: Float64Array, mask: Uint8Array, i: number): [number, number, number, number] | null {
  if (mask[i] !== 1) return null;
  const j = 4 * i;
  const rw = ref[j], rx = -ref[j + 1], ry = -ref[j + 2], rz = -ref[j + 3];
  if (!(Number.isFinite(rw) && Number.isFinite(rx) && Number.isFinite(ry) && Number.isFinite(rz))) return null;
  const aw = est[j], ax = est[j + 1], ay = est[j + 2], az = est[j + 3];
  let w = aw * rw - ax * rx - ay * ry - az * rz;
  let x = aw * rx + ax * rw + ay * rz - az * ry;
  let y = aw * ry - ax * rz + ay * rw + az * rx;
  let z = aw * rz + ax * ry - ay * rx + az * rw;
  const norm = Math.sqrt(w * w + x * x + y * y + z * z);
  if (!(norm > 1e-12) || !Number.isFinite(norm)) return null;
  const s = (w < 0 ? -1 : 1) / norm;
  w *= s;
  x *= s;
  y *= s;
  z *= s;
  scratch[0] = w;
  scratch[1] = x;
  scratch[2] = y;
  scratch[3] = z;
  return scratch;
}

/** Scores `est` (4·n) against a trial's reference on its movement rows. */
export function scoreTrial(est: Float64Array, trial: Pick<Trial, 'length' | 'quat' | 'movement'>, opts: { sixD: boolean }): ErrorScore {
  if (est.length !== 4 * trial.length) throw new RangeError(`scoreTrial: est has ${est.length} values, expected ${4 * trial.length}`);
  return scoreQuats(est, trial.quat, trial.movement, opts);
}

/** Mean of per-trial RMSEs (the benchmark's set score); `n` is summed. */
export function meanScore(scores: ErrorScore[]): ErrorScore {
  const k = scores.length;
  const mean = (f: (s: ErrorScore) => number): number => (k > 0 ? scores.reduce((a, s) => a + f(s), 0) / k : NaN);
  return {
    total_deg: mean((s) => s.total_deg),
    heading_deg: mean((s) => s.heading_deg),
    inclination_deg: mean((s) => s.inclination_deg),
    n: scores.reduce((a, s) => a + s.n, 0),
    headingOffset_deg: mean((s) => s.headingOffset_deg),
  };
}
