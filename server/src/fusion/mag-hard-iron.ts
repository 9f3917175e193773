/**
 * Online hard-iron estimate from rotation (a magnet fixed to the sensor, or a calibration that no
 * longer fits): in the 6D earth frame a homogeneous field h is constant, so every magnetometer
 * sample m (sensor frame, µT) with the 6D orientation R gives R·(m − b) = h. b and h follow from an
 * exponentially weighted least-squares fit over the last `tau` seconds; only sums are kept (R is a
 * rotation, RᵀR = I), so the fit costs a few multiplications per sample and a 3×3 solve now and
 * then. Directions the recent rotations do not excite keep their previous value (a ridge towards the
 * last fit). The estimate is
 * offered (`accepted`) only while the fit explains the field (RMS residual small against |h|):
 * a field that is not homogeneous (a magnet in the room) leaves a residual and is never taken for
 * a hard iron.
 */
import { ImuError } from '../errors.js';
import { doubleZeros } from './double-elements.js';

/** Settings. */
export interface MagHardIronConfig {
  /** Window (time constant of the exponential weights), s. */
  tau: number;
  /** Ridge weight: rotation spread (0…1, eigenvalue of the fit's normal matrix per sample) below which a direction keeps its previous value. */
  ridge: number;
  /** Largest RMS residual of an accepted fit, as a fraction of |h|. */
  maxResidual: number;
  /** Largest ratio of the first accepted fit's residual variance to that without an offset: the offset must explain the rest. */
  maxResidualRatio: number;
  /** Least fitted time before a fit is accepted, s. */
  minTime: number;
  /** Least rotation spread (smallest eigenvalue of the fit's normal matrix per sample, 0…1) for the first accepted fit. */
  minSpread: number;
  /** The same while the heading is known ({@link MagHardIronEstimator.headingKnown}): an offset is then a change, and the gyro holds heading meanwhile. */
  minSpreadKnown: number;
  /**
   * Time the newest readings must contradict the window's fit (residual over 1 s above twice
   * `maxResidual`) before the fit starts again with no offset, s: the magnet was removed or moved.
   */
  changeTime: number;
}

/** JSON state of a {@link MagHardIronEstimator}. */
export interface MagHardIronState {
  /** Weighted sums: n, ΣR (9), ΣRm (3), Σm (3), Σ|m|² — 17 numbers. */
  sums: number[];
  /** Current fit: b (3), h (3), relative RMS residual, fitted time s. */
  fit: number[];
  /** Accepted hard iron, µT (sensor frame). */
  accepted: number[];
  /** Whether a fit has been accepted yet. */
  hasAccepted: boolean;
  /** Samples since the last solve. */
  sinceSolve: number;
  /** Residual² of the newest readings against the fit (relative, low-passed over 1 s), and how long it has been too large, s. */
  recent?: number[];
}

/** Samples between two solves of the fit. */
const SOLVE_EVERY = 8;
/** Time constant of the newest readings' residual, s. */
const RECENT_TAU = 1;

// Indices into MagHardIronEstimator.k: settings and scalar state, doubles in one plain array (doubleZeros). As object
// fields their representation follows the values given (a Smi 0 first, a double later, a copied
// settings object per configure), and each change of the object's map deoptimises update and solve;
// solve runs every SOLVE_EVERY readings, so it then stays unoptimised for thousands of samples, and
// unoptimised code boxes every double it computes (an allocation). The same holds for a field
// written once and then rarely (whether and how often a fit was accepted): optimised code takes
// it for a constant until the next write deoptimises it.
const INV_TAU = 0, RIDGE = 1, MAX_RESIDUAL = 2, MAX_RESIDUAL_RATIO = 3, MIN_TIME = 4, MIN_SPREAD = 5, CHANGE_TIME = 6;
const RECENT_RES = 7, BAD_T = 8, ACCEPTED = 9, ACCEPT_COUNT = 10, MIN_SPREAD_KNOWN = 11, HEADING_KNOWN = 12, SLOTS = 13;

export class MagHardIronEstimator {
  private readonly k = doubleZeros(SLOTS);
  // n, S_R (row-major 9), S_y (3), S_m (3), S_mm
  private readonly s = doubleZeros(17);
  // b (3), h (3), residual ratio, fitted time
  private readonly fit = doubleZeros(8);
  /** Accepted hard iron, µT, sensor frame (subtract from the magnetometer). */
  readonly offset = doubleZeros(3);
  /** Field in the 6D earth frame of the accepted fit, µT. */
  readonly field = doubleZeros(3);
  private sinceSolve = 0;

  constructor(cfg: MagHardIronConfig) {
    this.configure(cfg);
    this.fit[6] = Infinity;
  }

  /** Whether a fit has been accepted. */
  get hasAccepted(): boolean {
    return this.k[ACCEPTED] !== 0;
  }

  /**
   * Whether the heading is known now (the caller's field reference was verified by rotation): the
   * first offset then needs `minSpreadKnown`. An offset fitted from little rotation is uncertain in
   * some direction, and its error biases the corrected heading for as long as it is applied. With
   * no heading known any offset beats none; with one known the gyro holds heading while the rotation
   * that determines the offset comes.
   */
  set headingKnown(known: boolean) {
    this.k[HEADING_KNOWN] = known ? 1 : 0;
  }

  /** Incremented whenever {@link offset} changes. */
  get acceptCount(): number {
    return this.k[ACCEPT_COUNT];
  }

  /** New settings (sums kept). */
  configure(cfg: MagHardIronConfig): void {
    const k = this.k;
    k[INV_TAU] = cfg.tau > 0 ? 1 / cfg.tau : Infinity;
    k[RIDGE] = cfg.ridge;
    k[MAX_RESIDUAL] = cfg.maxResidual;
    k[MAX_RESIDUAL_RATIO] = cfg.maxResidualRatio;
    k[MIN_TIME] = cfg.minTime;
    k[MIN_SPREAD] = cfg.minSpread;
    k[MIN_SPREAD_KNOWN] = cfg.minSpreadKnown;
    k[CHANGE_TIME] = cfg.changeTime;
  }

  /**
   * The next reading, written by the caller before {@link update}: dt s since the previous one
   * (Infinity for the first), the 6D orientation [w,x,y,z] (sensor to 6D earth) and the raw field
   * µT (sensor frame). An array, not arguments: numbers passed to a call V8 does not inline are
   * boxed (an allocation per reading).
   */
  readonly input = doubleZeros(8);

  /** Adds the reading in {@link input}; {@link offset} changes when a fit is accepted. */
  update(): void {
    const inp = this.input;
    let dt = inp[0];
    const qw = inp[1], qx = inp[2], qy = inp[3], qz = inp[4], mx = inp[5], my = inp[6], mz = inp[7];
    const s = this.s;
    // Weight of the past: e^(−dt/τ) to first order (dt/τ ≈ 1e-3: the error is below 1e-6 of a weight).
    if (!(dt < Infinity)) dt = 0; // the first reading
    const kk = this.k;
    const d = dt * kk[INV_TAU];
    const l = d < 1 ? 1 - d : 0;
    const r0 = 1 - 2 * (qy * qy + qz * qz), r1 = 2 * (qx * qy - qw * qz), r2 = 2 * (qx * qz + qw * qy);
    const r3 = 2 * (qx * qy + qw * qz), r4 = 1 - 2 * (qx * qx + qz * qz), r5 = 2 * (qy * qz - qw * qx);
    const r6 = 2 * (qx * qz - qw * qy), r7 = 2 * (qy * qz + qw * qx), r8 = 1 - 2 * (qx * qx + qy * qy);
    s[0] = l * s[0] + 1;
    s[1] = l * s[1] + r0; s[2] = l * s[2] + r1; s[3] = l * s[3] + r2;
    s[4] = l * s[4] + r3; s[5] = l * s[5] + r4; s[6] = l * s[6] + r5;
    s[7] = l * s[7] + r6; s[8] = l * s[8] + r7; s[9] = l * s[9] + r8;
    s[10] = l * s[10] + r0 * mx + r1 * my + r2 * mz;
    s[11] = l * s[11] + r3 * mx + r4 * my + r5 * mz;
    s[12] = l * s[12] + r6 * mx + r7 * my + r8 * mz;
    s[13] = l * s[13] + mx; s[14] = l * s[14] + my; s[15] = l * s[15] + mz;
    s[16] = l * s[16] + mx * mx + my * my + mz * mz;
    const f = this.fit;
    f[7] += dt;
    // The newest reading against the window's fit: a magnet removed or moved shows here first.
    const hh = f[3] * f[3] + f[4] * f[4] + f[5] * f[5];
    if (hh > 0) {
      const ex = mx - f[0], ey = my - f[1], ez = mz - f[2];
      const e0 = r0 * ex + r1 * ey + r2 * ez - f[3];
      const e1 = r3 * ex + r4 * ey + r5 * ez - f[4];
      const e2 = r6 * ex + r7 * ey + r8 * ez - f[5];
      const k = dt < RECENT_TAU ? dt / RECENT_TAU : 1;
      kk[RECENT_RES] += k * ((e0 * e0 + e1 * e1 + e2 * e2) / hh - kk[RECENT_RES]);
      const th = 2 * kk[MAX_RESIDUAL];
      if (kk[RECENT_RES] > th * th) {
        kk[BAD_T] += dt;
        if (kk[BAD_T] >= kk[CHANGE_TIME]) this.restart();
      } else {
        kk[BAD_T] = 0;
      }
    }
    if (++this.sinceSolve >= SOLVE_EVERY) {
      this.sinceSolve = 0;
      this.solve();
    }
  }

  /** Solves the fit from the sums and accepts it if it explains the field. */
  private solve(): void {
    const s = this.s, f = this.fit, k = this.k;
    const n = s[0];
    if (!(n > 0)) return;
    const inv = 1 / n;
    const a0 = s[1], a1 = s[2], a2 = s[3], a3 = s[4], a4 = s[5], a5 = s[6], a6 = s[7], a7 = s[8], a8 = s[9];
    // M = n I − S_Rᵀ S_R / n + ridge·n I (symmetric); rhs = S_m − S_Rᵀ S_y / n.
    const ridge = k[RIDGE];
    const rg = n * (1 + ridge);
    const m00 = rg - (a0 * a0 + a3 * a3 + a6 * a6) * inv;
    const m01 = -(a0 * a1 + a3 * a4 + a6 * a7) * inv;
    const m02 = -(a0 * a2 + a3 * a5 + a6 * a8) * inv;
    const m11 = rg - (a1 * a1 + a4 * a4 + a7 * a7) * inv;
    const m12 = -(a1 * a2 + a4 * a5 + a7 * a8) * inv;
    const m22 = rg - (a2 * a2 + a5 * a5 + a8 * a8) * inv;
    const y0 = s[10], y1 = s[11], y2 = s[12];
    // The ridge pulls towards the previous fit (not 0), so excited directions converge unbiased.
    const rp = n * ridge;
    const g0 = s[13] - (a0 * y0 + a3 * y1 + a6 * y2) * inv + rp * f[0];
    const g1 = s[14] - (a1 * y0 + a4 * y1 + a7 * y2) * inv + rp * f[1];
    const g2 = s[15] - (a2 * y0 + a5 * y1 + a8 * y2) * inv + rp * f[2];
    const c00 = m11 * m22 - m12 * m12, c01 = m02 * m12 - m01 * m22, c02 = m01 * m12 - m02 * m11;
    const det = m00 * c00 + m01 * c01 + m02 * c02;
    // det > 0 and finite, written as one comparison: with Number.isFinite here TurboFan boxed a double per solve.
    if (!(det > 0 && det < Infinity)) return;
    const c11 = m00 * m22 - m02 * m02, c12 = m01 * m02 - m00 * m12, c22 = m00 * m11 - m01 * m01;
    const id = 1 / det;
    const b0 = (c00 * g0 + c01 * g1 + c02 * g2) * id;
    const b1 = (c01 * g0 + c11 * g1 + c12 * g2) * id;
    const b2 = (c02 * g0 + c12 * g1 + c22 * g2) * id;
    // h = (S_y − S_R b) / n
    const h0 = (y0 - (a0 * b0 + a1 * b1 + a2 * b2)) * inv;
    const h1 = (y1 - (a3 * b0 + a4 * b1 + a5 * b2)) * inv;
    const h2 = (y2 - (a6 * b0 + a7 * b1 + a8 * b2)) * inv;
    const hh = h0 * h0 + h1 * h1 + h2 * h2;
    // Σw|R(m − b) − h|² from the sums.
    const sRb0 = a0 * b0 + a1 * b1 + a2 * b2, sRb1 = a3 * b0 + a4 * b1 + a5 * b2, sRb2 = a6 * b0 + a7 * b1 + a8 * b2;
    const rss = s[16] - 2 * (b0 * s[13] + b1 * s[14] + b2 * s[15]) + n * (b0 * b0 + b1 * b1 + b2 * b2)
      - 2 * (h0 * y0 + h1 * y1 + h2 * y2) + 2 * (h0 * sRb0 + h1 * sRb1 + h2 * sRb2) + n * hh;
    const ratio = hh > 0 ? Math.sqrt((rss > 0 ? rss : 0) * inv / hh) : Infinity;
    // Without an offset: h₀ = S_y / n, Σw|Rm − h₀|² = S_mm − n|h₀|².
    const rss0 = s[16] - (y0 * y0 + y1 * y1 + y2 * y2) * inv;
    f[0] = b0; f[1] = b1; f[2] = b2; f[3] = h0; f[4] = h1; f[5] = h2; f[6] = ratio;
    // The first offset must explain most of what no offset leaves (an offset is a claim); once one is
    // accepted, every good fit replaces it (the least-squares fit explains the window best).
    const minSpread = k[HEADING_KNOWN] !== 0 && k[MIN_SPREAD_KNOWN] > k[MIN_SPREAD] ? k[MIN_SPREAD_KNOWN] : k[MIN_SPREAD];
    if (ratio <= k[MAX_RESIDUAL] && f[7] >= k[MIN_TIME] && (k[ACCEPTED] !== 0 || (rss <= k[MAX_RESIDUAL_RATIO] * rss0 && (minSpread === 0 || this.spread(m00 - n * ridge, m01, m02, m11 - n * ridge, m12, m22 - n * ridge) >= minSpread * n)))) {
      this.offset[0] = b0; this.offset[1] = b1; this.offset[2] = b2;
      this.field[0] = h0; this.field[1] = h1; this.field[2] = h2;
      k[ACCEPTED] = 1;
      k[ACCEPT_COUNT] += 1;
    }
  }

  /** Smallest eigenvalue of the fit's normal matrix (only with `minSpread` > 0, once per solve). */
  private spread(a00: number, a01: number, a02: number, a11: number, a12: number, a22: number): number {
    return minEigenvalue(a00, a01, a02, a11, a12, a22);
  }

  /** Starts the fit again with no offset (sums, fit and accepted offset cleared; {@link acceptCount} counts it). */
  private restart(): void {
    const n = this.k[ACCEPT_COUNT];
    this.reset();
    this.k[ACCEPT_COUNT] = n + 1;
  }

  /** Relative RMS residual of the last fit (Infinity before one). */
  get residual(): number {
    return this.fit[6];
  }

  reset(): void {
    this.s.fill(0);
    this.fit.fill(0);
    this.fit[6] = Infinity;
    this.offset.fill(0);
    this.field.fill(0);
    this.k[ACCEPTED] = 0;
    this.k[ACCEPT_COUNT] = 0;
    this.sinceSolve = 0;
    this.k[RECENT_RES] = 0;
    this.k[BAD_T] = 0;
  }

  getState(): MagHardIronState {
    return {
      sums: Array.from(this.s),
      fit: Array.from(this.fit, (v) => (Number.isFinite(v) ? v : -1)),
      accepted: [...Array.from(this.offset), ...Array.from(this.field)],
      hasAccepted: this.hasAccepted,
      sinceSolve: this.sinceSolve,
      recent: [this.k[RECENT_RES], this.k[BAD_T]],
    };
  }

  setState(st: MagHardIronState): void {
    if (!st || !Array.isArray(st.sums) || st.sums.length !== 17 || !Array.isArray(st.fit) || st.fit.length !== 8 || !Array.isArray(st.accepted) || st.accepted.length !== 6) {
      throw new ImuError('IMU_ERR_BAD_OPTION', "option 'state': hard-iron state is malformed", { option: 'state' });
    }
    for (let i = 0; i < 17; i++) this.s[i] = Number(st.sums[i]);
    for (let i = 0; i < 8; i++) this.fit[i] = Number(st.fit[i]);
    if (this.fit[6] < 0) this.fit[6] = Infinity;
    for (let i = 0; i < 3; i++) {
      this.offset[i] = Number(st.accepted[i]);
      this.field[i] = Number(st.accepted[3 + i]);
    }
    this.k[ACCEPTED] = st.hasAccepted === true ? 1 : 0;
    this.sinceSolve = Number(st.sinceSolve) || 0;
    this.k[RECENT_RES] = Number(st.recent?.[0]) || 0;
    this.k[BAD_T] = Number(st.recent?.[1]) || 0;
  }
}

/** Smallest eigenvalue of the symmetric 3×3 matrix [[a00 a01 a02] [· a11 a12] [· · a22]] (closed form). */
function minEigenvalue(a00: number, a01: number, a02: number, a11: number, a12: number, a22: number): number {
  const q = (a00 + a11 + a22) / 3;
  const p1 = a01 * a01 + a02 * a02 + a12 * a12;
  const d0 = a00 - q, d1 = a11 - q, d2 = a22 - q;
  const p2 = d0 * d0 + d1 * d1 + d2 * d2 + 2 * p1;
  if (!(p2 > 1e-30 * q * q)) return q; // a multiple of I
  const p = Math.sqrt(p2 / 6);
  const ip = 1 / p;
  const b00 = d0 * ip, b11 = d1 * ip, b22 = d2 * ip, b01 = a01 * ip, b02 = a02 * ip, b12 = a12 * ip;
  const det = b00 * (b11 * b22 - b12 * b12) - b01 * (b01 * b22 - b12 * b02) + b02 * (b01 * b12 - b11 * b02);
  const r = det / 2;
  const phi = Math.acos(r <= -1 ? -1 : r >= 1 ? 1 : r) / 3;
  return q + 2 * p * Math.cos(phi + (2 * Math.PI) / 3);
}
