/**
 * Offline (non-causal) orientation for recordings. The 6D estimate is VQF without magnetometer run
 * forward, then backward in time, then forward again, and the last two passes blended. Running
 * backward means feeding the negated gyro in reverse order; a filter state is turned around by
 * negating everything that holds the rate (bias, rate low-passes). Each of the two blended passes
 * starts from the other direction's converged end state, and their lags point in opposite
 * directions, so the average cancels most of them.
 *
 * 9D adds a heading offset δ(t) to that 6D estimate: the 6D heading is excellent short-term and
 * only drifts slowly, so δ is modelled as a random walk and estimated with a Rauch–Tung–Striebel
 * smoother from the magnetometer heading seen in the 6D frame. Samples whose field norm or dip
 * (centred moving average) leave the recording's median by more than a tolerance are disturbed
 * and dropped, together with a margin around each disturbance (a field passes through plausible
 * values on its way in and out). The heading noise grows with the rotation rate, since mag/gyro
 * timing mismatch and tilt errors turn into heading errors in proportion to it.
 *
 * The online 9D filter runs over the recording first, and the smoother builds on what it found:
 * its hard-iron offset is removed from the field, and where the field is dropped its heading
 * (relative to the smoothed 6D estimate) is a weak measurement of δ. A constant median test cannot see a magnet
 * attached from the start (the median is the disturbed field), and a long disturbance would
 * otherwise be bridged by the random walk alone, which knows nothing the online filter did not.
 * The online heading is evidence only where the online filter's field reference is verified (it
 * matched the field during rotation): before that its heading is the heading of whatever field it
 * met first, a magnet's included, and the smoother would carry that error into the motion. Nor is
 * it evidence where the online filter gives in to a field it judges disturbed (VQF's rule after
 * `magMaxRejectionTime` of muting): its heading then follows the disturbance.
 */
import { wrapAngle } from '../math/angle.js';
import { VqfFilter, type VqfParams, type VqfState } from './vqf-filter.js';
import type { Quat } from '../math/quat.js';
import type { Vec3 } from '../math/vec3.js';
import { checkOption } from '../errors.js';

/** Samples to smooth: `t` s, `gyr` rad/s, `acc` m/s², `mag` µT, vectors 3·n interleaved. */
interface SmoothInput {
  t: Float64Array;
  gyr: Float64Array;
  acc: Float64Array;
  mag: Float64Array;
  length: number;
}

/** Settings of the 9D heading-offset smoother. */
interface OfflineHeadingParams {
  /**
   * Magnetometer heading error per sample, rad (default 0.15): the field's heading in the smoothed
   * 6D frame errs by tilt error × tan(dip), calibration residuals that change with orientation and
   * sensor noise, several degrees in all and correlated over seconds, which a white-noise model
   * can only cover with a larger variance (docs/fusion.md, offline smoother).
   */
  headingNoise: number;
  /** Extra heading noise per rad/s of rotation rate, s (default 0.03). */
  headingRateNoise: number;
  /** Random-walk rate of the 6D heading drift, rad/√s (default 1e-3). */
  headingDrift: number;
  /** Width of the centred moving average of field norm and dip, s (default 0.5). */
  fieldWindow: number;
  /** Relative field norm tolerance around the recording's median (default 0.05). */
  fieldNormTol: number;
  /** Field dip tolerance around the recording's median, rad (default 4°). */
  fieldDipTol: number;
  /**
   * Rotation rate above which a sample shows whether the field is homogeneous, rad/s (default 0.35,
   * VQF's `magNewMinGyr` of 20°/s; 0: not used). Where the median field of such samples disagrees
   * with the whole recording's by more than the tolerances, it is the reference of the median test
   * (docs/fusion.md, offline smoother).
   */
  motionReferenceRate: number;
  /** Margin dropped on both sides of a disturbed stretch, s (default 1). */
  disturbanceMargin: number;
  /** 1: a magnetometer value repeated on following rows (held) is used once (default 1; 0: every row). */
  newMagSamplesOnly: number;
  /**
   * Noise of the online filter's heading per sample, rad (default 0.5; 0: not used). It is a
   * measurement of δ wherever the field is not trusted: weak over a short gap, which the random
   * walk bridges from the trusted field on both sides, and decisive over a long one.
   */
  onlineHeadingNoise: number;
  /**
   * 1: the online heading is a measurement only where the online filter's field reference is
   * verified (matched the field during `magNewFirstTime` of rotation, or accepted after rotation)
   * (default 1; 0: everywhere the field is dropped).
   */
  onlineVerifiedOnly: number;
  /**
   * 1: not where the online filter corrects its heading from a field it judges disturbed (after
   * `magMaxRejectionTime` of muting it gives in to that field) (default 1; 0: also there).
   */
  onlineUndisturbedOnly: number;
  /**
   * Heading bias of a field corrected with a fitted hard-iron offset, rad (default 0.1; 0: none).
   * The online fit's offset errs by a few µT (1–6 µT on the synthetic sets), and an error e µT turns
   * the field's heading by up to e / B_h (B_h 15–17 µT here: 2 µT is 0.12 rad); a raw field (no
   * offset removed) has no such bias. The bias is a state of its own, new with each change of the
   * online offset, so a field after a new offset is tied to δ through the gyro-carried heading
   * across the change, not taken at face value (docs/fusion.md, offline smoother).
   */
  hardIronBias: number;
  /**
   * 1: the online heading is a measurement only where the online filter's field reference is the
   * field this smoother takes for the earth's (norm and dip within the tolerances of the median
   * test's reference) (default 1; 0: whatever its reference).
   */
  onlineSameReference: number;
  /**
   * 1: where the online filter fits an offset after a stretch without one, that offset is taken
   * back over the stretch if it brings the field there nearer the reference: a magnet attached from
   * the start is there before its fit (default 1; 0: the online offsets as they were).
   */
  backdateOffset: number;
}

const DEFAULT_OFFLINE_HEADING_PARAMS: Readonly<OfflineHeadingParams> = Object.freeze({
  headingNoise: 0.15,
  headingRateNoise: 0.03,
  headingDrift: 1e-3,
  fieldWindow: 0.5,
  fieldNormTol: 0.05,
  fieldDipTol: (4 * Math.PI) / 180,
  motionReferenceRate: 0.35,
  disturbanceMargin: 1,
  newMagSamplesOnly: 1,
  onlineHeadingNoise: 0.5,
  onlineVerifiedOnly: 1,
  onlineUndisturbedOnly: 1,
  hardIronBias: 0.1,
  onlineSameReference: 1,
  backdateOffset: 1,
});

/** Options of {@link smoothOffline}. */
interface SmoothOptions {
  /** Use the magnetometer (9D); false gives a 6D estimate. */
  useMag: boolean;
  /** VQF parameters for all passes (defaults: {@link DEFAULT_VQF_PARAMS}). */
  params?: Partial<VqfParams>;
  /** Heading-offset smoother settings for 9D (defaults: {@link DEFAULT_OFFLINE_HEADING_PARAMS}). */
  heading?: Partial<OfflineHeadingParams>;
}

/** Smoothed sensor-to-earth orientation per sample, `[w,x,y,z]` × n (ENU). */
export function smoothOffline(input: SmoothInput, opts: SmoothOptions): Float64Array {
  const n = input.length;
  checkOption(Number.isInteger(n) && n >= 2, 'length', 'needs at least two samples');
  checkOption(input.t.length >= n && input.gyr.length >= 3 * n && input.acc.length >= 3 * n && input.mag.length >= 3 * n, 'input', 'arrays shorter than length');
  const heading = { ...DEFAULT_OFFLINE_HEADING_PARAMS, ...opts.heading };
  for (const [key, v] of Object.entries(heading)) {
    checkOption(Object.hasOwn(DEFAULT_OFFLINE_HEADING_PARAMS, key), key, 'unknown offline heading parameter');
    checkOption(typeof v === 'number' && Number.isFinite(v) && v >= 0, key, 'must be a finite number ≥ 0');
  }
  const q = smooth6D(input, opts.params);
  if (opts.useMag) {
    const held = heldRows(input.mag, n);
    applyHeadingOffset(q, input, heading, onlineReference(q, input, held, opts.params), held);
  }
  return q;
}

/** Forward-backward 6D VQF: 4·n quaternions. */
function smooth6D(input: SmoothInput, params: Partial<VqfParams> | undefined): Float64Array {
  const n = input.length;
  // Without the online gyro scale estimate (docs/fusion.md): with it the 9D dev total is 1.674° against 1.609°, not
  // investigated (reverseState, for one, does not reverse its low-passes of R·diag ω).
  const filter = new VqfFilter({ gyroScaleEstEnabled: false, ...params });

  // Pass 1: forward from scratch, only to reach a converged end state.
  runForward(filter, input, null);
  // Pass 2: backward from that end state.
  const back = new Float64Array(4 * n);
  filter.setState(reverseState(filter.getState()));
  runBackward(filter, input, back);
  // Pass 3: forward again from the backward pass's start-of-recording state.
  const fwd = new Float64Array(4 * n);
  filter.setState(reverseState(filter.getState()));
  runForward(filter, input, fwd);

  for (let i = 0; i < n; i++) blendInto(fwd, back, 4 * i, 0.5);
  return fwd;
}

/** What the online 9D filter made of the recording: per sample its heading offset from the smoothed 6D estimate and its hard-iron offset. */
interface OnlineReference {
  /** δ_online,i: q_online,i ≈ Rz(δ) ⊗ q_i, rad. */
  delta: Float64Array;
  /** The hard-iron offset the online filter removed from sample i, µT, 3·n. */
  offset: Float64Array;
  /** 1 where the online filter's field reference was verified at sample i. */
  verified: Uint8Array;
  /** 1 where the online filter corrected its heading from a field it judged disturbed at sample i. */
  fromDisturbed: Uint8Array;
  /** The online filter's field reference at sample i: norm µT (0: none), 2·i, and dip rad, 2·i + 1. */
  reference: Float64Array;
}

/** Runs the online 9D VQF forward over `input` (each magnetometer value once, as it arrived) against the smoothed 6D `q`. */
function onlineReference(q: Float64Array, input: SmoothInput, held: Uint8Array, params: Partial<VqfParams> | undefined): OnlineReference {
  const { t, gyr, acc, mag, length: n } = input;
  const filter = new VqfFilter(params);
  const delta = new Float64Array(n);
  const offset = new Float64Array(3 * n);
  const verified = new Uint8Array(n);
  const fromDisturbed = new Uint8Array(n);
  const reference = new Float64Array(2 * n);
  const ref: [number, number] = [0, 0];
  const g: Vec3 = [0, 0, 0], a: Vec3 = [0, 0, 0], m: Vec3 = [0, 0, 0], o: Vec3 = [0, 0, 0];
  const qo: Quat = [1, 0, 0, 0];
  for (let i = 0; i < n; i++) {
    const k = 3 * i, j = 4 * i;
    load(gyr, i, 1, g);
    load(acc, i, 1, a);
    load(mag, i, 1, m);
    const newMag = Number.isFinite(m[0]) && !held[i];
    filter.update(g, a, newMag ? m : null, i > 0 ? t[i] - t[i - 1] : t[1] - t[0]);
    verified[i] = filter.magReferenceVerified ? 1 : 0;
    fromDisturbed[i] = filter.magCorrectingFromDisturbed ? 1 : 0;
    filter.getQuat(qo);
    filter.getHardIronOffset(o);
    filter.getMagReference(ref);
    reference[2 * i] = ref[0];
    reference[2 * i + 1] = ref[1];
    offset[k] = o[0];
    offset[k + 1] = o[1];
    offset[k + 2] = o[2];
    // e = q_online ⊗ q_i⁻¹; its rotation about the vertical is the online heading offset.
    const w = q[j], x = q[j + 1], y = q[j + 2], z = q[j + 3];
    const ew = qo[0] * w + qo[1] * x + qo[2] * y + qo[3] * z;
    const ez = -qo[0] * z - qo[1] * y + qo[2] * x + qo[3] * w;
    delta[i] = 2 * Math.atan2(ez, ew);
  }
  return { delta, offset, verified, fromDisturbed, reference };
}

/**
 * q_i ← Rz(δ_i) ⊗ q_i in place, δ smoothed from the magnetometer heading in the frame of `q` (the
 * field with the online filter's hard-iron offset removed) where the field is trustworthy, and
 * from the online filter's own heading where it is not (see the file comment).
 */
function applyHeadingOffset(q: Float64Array, input: SmoothInput, p: OfflineHeadingParams, online: OnlineReference, held: Uint8Array): void {
  const { t, gyr, length: n } = input;
  const off = Float64Array.from(online.offset);
  const z = new Float64Array(n);
  const norm = new Float64Array(n);
  const dip = new Float64Array(n);
  const rate = (n - 1) / (t[n - 1] - t[0]);
  const half = Math.round((p.fieldWindow * rate) / 2);
  fieldInFrame(q, input.mag, off, n, z, norm, dip);
  let [refNorm, refDip] = fieldReference(centredMean(Float64Array.from(norm), half), centredMean(Float64Array.from(dip), half), gyr, p);
  if (p.backdateOffset) {
    const changed = backdateOffsets(off, n, norm, dip, held, refNorm, refDip, p, (o) => fieldInFrame(q, input.mag, o, n, z, norm, dip));
    fieldInFrame(q, input.mag, off, n, z, norm, dip);
    if (changed) [refNorm, refDip] = fieldReference(centredMean(Float64Array.from(norm), half), centredMean(Float64Array.from(dip), half), gyr, p);
  }
  centredMean(norm, half);
  centredMean(dip, half);
  const ok = new Uint8Array(n);
  for (let i = 0; i < n; i++) {
    const good = Math.abs(norm[i] - refNorm) <= p.fieldNormTol * refNorm && Math.abs(dip[i] - refDip) <= p.fieldDipTol && Number.isFinite(z[i]);
    ok[i] = good ? 1 : 0;
  }
  erodeValid(ok, Math.round(p.disturbanceMargin * rate));

  // Measurement variance per sample: r_i = headingNoise² + (headingRateNoise·|ω_i|)² for the
  // field; onlineHeadingNoise² for the online filter's heading, taken wherever the field is not
  // (and the online filter's reference is verified, with onlineVerifiedOnly, and it does not
  // follow a field it judges disturbed, with onlineUndisturbedOnly).
  const r = new Float64Array(n);
  const fromField = new Uint8Array(n);
  const r0 = p.headingNoise * p.headingNoise;
  const rOnline = p.onlineHeadingNoise * p.onlineHeadingNoise;
  for (let i = 0; i < n; i++) {
    if (!ok[i]) {
      const on = online.reference[2 * i];
      const earthRef = !p.onlineSameReference || (Math.abs(on - refNorm) <= p.fieldNormTol * refNorm && Math.abs(online.reference[2 * i + 1] - refDip) <= p.fieldDipTol);
      if (rOnline > 0 && earthRef && (online.verified[i] || !p.onlineVerifiedOnly) && !(online.fromDisturbed[i] && p.onlineUndisturbedOnly)) {
        z[i] = online.delta[i];
        r[i] = rOnline;
        ok[i] = 1;
      }
      continue;
    }
    // A magnetometer sample held over several IMU rows is one measurement, not one per row.
    if (p.newMagSamplesOnly && held[i]) {
      ok[i] = 0;
      continue;
    }
    const k = 3 * i;
    const sr = p.headingRateNoise * Math.sqrt(gyr[k] * gyr[k] + gyr[k + 1] * gyr[k + 1] + gyr[k + 2] * gyr[k + 2]);
    r[i] = r0 + sr * sr;
    fromField[i] = 1;
  }
  const rho = new Float64Array(n), qb = new Float64Array(n);
  hardIronBiasModel(off, n, p.hardIronBias, rho, qb);
  const xs = new Float64Array(n);
  smoothHeading(z, ok, r, fromField, t, p.headingDrift * p.headingDrift, rho, qb, xs);
  for (let i = 0; i < n; i++) rotateHeading(q, i, xs[i]);
}

/**
 * The field's hard-iron bias b per sample as b_i = ρ_i·b_{i−1} + v_i, Var v_i = `qb`_i (into
 * `rho`, `qb`): 0 where no offset is removed (the raw field); a new value of variance `sigma`²,
 * independent of the one before, wherever the online offset changes (each accepted fit is a new
 * estimate with an error of its own); constant in between.
 */
function hardIronBiasModel(offset: Float64Array, n: number, sigma: number, rho: Float64Array, qb: Float64Array): void {
  const s2 = sigma * sigma;
  for (let i = 0; i < n; i++) {
    const k = 3 * i;
    if (!(s2 > 0) || (offset[k] === 0 && offset[k + 1] === 0 && offset[k + 2] === 0)) continue; // ρ = 0, qb = 0: b = 0
    const changed = i === 0 || offset[k] !== offset[k - 3] || offset[k + 1] !== offset[k - 2] || offset[k + 2] !== offset[k - 1];
    rho[i] = changed ? 0 : 1;
    qb[i] = changed ? s2 : 0;
  }
}

/** Prior variance of δ before any measurement, rad² (the heading is unknown). */
const UNKNOWN = 1e4;
/** Variance of a bias held at 0 (the raw field), rad²: not 0, so that the predicted covariance stays invertible. */
const NO_BIAS = 1e-12;

/**
 * Rauch–Tung–Striebel smoother of x = [δ, b]: δ a random walk (rate variance `qd` rad²/s), b the
 * field's hard-iron bias, b_i = ρ_i·b_{i−1} + w_i with Var w_i = `qb`_i (ρ = 0 and qb = 0: b = 0).
 * A measurement `z`_i rad of variance `r`_i where `ok`_i sees δ + b where `fromField`_i (the
 * field's heading), δ alone elsewhere (the online filter's heading). The smoothed δ into `xs`.
 */
function smoothHeading(z: Float64Array, ok: Uint8Array, r: Float64Array, fromField: Uint8Array, t: Float64Array, qd: number, rho: Float64Array, qb: Float64Array, xs: Float64Array): void {
  const n = z.length;
  // Filtered mean and covariance [P00, P01, P11] per sample (after the update).
  const xf = new Float64Array(2 * n), pf = new Float64Array(3 * n);
  let d = 0, b = 0, p00 = UNKNOWN, p01 = 0, p11 = NO_BIAS;
  for (let i = 0; i < n; i++) {
    if (i > 0) {
      // Predict: δ += walk, b ← ρ·b + w.
      const c = rho[i];
      p00 += qd * (t[i] - t[i - 1]);
      p01 *= c;
      p11 = c * c * p11 + (qb[i] > 0 ? qb[i] : c > 0 ? 0 : NO_BIAS);
      b *= c;
    }
    if (ok[i]) {
      const h1 = fromField[i];
      // H = [1, h1]; S = H P Hᵀ + r; K = P Hᵀ / S.
      const ph0 = p00 + h1 * p01, ph1 = p01 + h1 * p11;
      const sv = ph0 + h1 * ph1 + r[i];
      const k0 = ph0 / sv, k1 = ph1 / sv;
      const innov = wrapAngle(z[i] - d - h1 * b);
      d = wrapAngle(d + k0 * innov);
      b += k1 * innov;
      p00 -= k0 * ph0;
      p01 -= k0 * ph1;
      p11 -= k1 * ph1;
    }
    xf[2 * i] = d;
    xf[2 * i + 1] = b;
    pf[3 * i] = p00;
    pf[3 * i + 1] = p01;
    pf[3 * i + 2] = p11;
  }
  let sd = xf[2 * (n - 1)], sbias = xf[2 * n - 1];
  xs[n - 1] = sd;
  for (let i = n - 2; i >= 0; i--) {
    // C = P_f Fᵀ P_pred⁻¹ with F = diag(1, ρ_{i+1}); x_s,i = x_f,i + C (x_s,i+1 − F x_f,i).
    const c = rho[i + 1];
    const a00 = pf[3 * i], a01 = pf[3 * i + 1], a11 = pf[3 * i + 2];
    const q00 = a00 + qd * (t[i + 1] - t[i]), q01 = c * a01;
    const q11 = c * c * a11 + (qb[i + 1] > 0 ? qb[i + 1] : c > 0 ? 0 : NO_BIAS);
    const det = q00 * q11 - q01 * q01;
    // P_f Fᵀ = [[a00, c·a01], [a01, c·a11]]
    const f00 = a00, f01 = c * a01, f10 = a01, f11 = c * a11;
    const c00 = (f00 * q11 - f01 * q01) / det, c01 = (f01 * q00 - f00 * q01) / det;
    const c10 = (f10 * q11 - f11 * q01) / det, c11 = (f11 * q00 - f10 * q01) / det;
    const e0 = wrapAngle(sd - xf[2 * i]), e1 = sbias - c * xf[2 * i + 1];
    sd = wrapAngle(xf[2 * i] + c00 * e0 + c01 * e1);
    sbias = xf[2 * i + 1] + c10 * e0 + c11 * e1;
    xs[i] = sd;
  }
}

/** The field `mag` − `off` (µT, 3·n) in the frame of `q`: its heading atan2(x, y) into `z`, norm µT into `norm`, dip rad into `dip`. */
function fieldInFrame(q: Float64Array, mag: Float64Array, off: Float64Array, n: number, z: Float64Array, norm: Float64Array, dip: Float64Array): void {
  for (let i = 0; i < n; i++) {
    const j = 4 * i, k = 3 * i;
    const w = q[j], x = q[j + 1], y = q[j + 2], qz = q[j + 3];
    const mx = mag[k] - off[k], my = mag[k + 1] - off[k + 1], mz = mag[k + 2] - off[k + 2];
    const tx = 2 * (y * mz - qz * my), ty = 2 * (qz * mx - x * mz), tz = 2 * (x * my - y * mx);
    const ex = mx + w * tx + (y * tz - qz * ty);
    const ey = my + w * ty + (qz * tx - x * tz);
    const ez = mz + w * tz + (x * ty - y * tx);
    const nm = Math.sqrt(ex * ex + ey * ey + ez * ez);
    z[i] = Math.atan2(ex, ey);
    norm[i] = nm;
    dip[i] = nm > 0 ? -Math.asin(Math.max(-1, Math.min(1, ez / nm))) : NaN;
  }
}

/**
 * A magnet fixed to the sensor was there before the online fit found it if the fitted offset
 * explains the raw field before it too: for each stretch without an offset that ends in a fit,
 * the fit's last offset (it has seen most of the magnet) is taken back over the stretch where it
 * brings the field nearer the reference (mean squared deviation of norm and dip, each over its
 * tolerance, on new samples). `refield(off)` recomputes `norm`, `dip` for offsets `off`. Returns
 * whether any stretch was changed.
 */
function backdateOffsets(off: Float64Array, n: number, norm: Float64Array, dip: Float64Array, held: Uint8Array, refNorm: number, refDip: number, p: OfflineHeadingParams, refield: (o: Float64Array) => void): boolean {
  const raw = (i: number): boolean => off[3 * i] === 0 && off[3 * i + 1] === 0 && off[3 * i + 2] === 0;
  const stretches: [number, number, number][] = []; // [from, to, index of the fit's last offset]
  for (let a = 0; a < n; ) {
    if (!raw(a)) { a++; continue; }
    let b = a;
    while (b < n && raw(b)) b++;
    let c = b;
    while (c < n && !raw(c)) c++;
    if (b < n) stretches.push([a, b, c - 1]);
    a = c;
  }
  if (stretches.length === 0) return false;
  const deviation = (from: number, to: number): number => {
    let sum = 0, count = 0;
    for (let i = from; i < to; i++) {
      if (held[i] || !Number.isFinite(dip[i])) continue;
      const dn = (norm[i] - refNorm) / (p.fieldNormTol * refNorm), dd = (dip[i] - refDip) / p.fieldDipTol;
      sum += dn * dn + dd * dd;
      count++;
    }
    return count > 0 ? sum / count : Infinity;
  };
  const before = stretches.map(([a, b]) => deviation(a, b));
  const trial = Float64Array.from(off);
  for (const [a, b, c] of stretches) for (let i = a; i < b; i++) trial.set(off.subarray(3 * c, 3 * c + 3), 3 * i);
  refield(trial);
  let changed = false;
  stretches.forEach(([a, b], s) => {
    if (!(deviation(a, b) < before[s])) return;
    off.set(trial.subarray(3 * a, 3 * b), 3 * a);
    changed = true;
  });
  return changed;
}

/** Fewest samples, as a share of the recording, that rotate fast enough to give a reference of their own. */
const MIN_MOTION_SHARE = 0.1;

/**
 * The field's reference norm (µT) and dip (rad) for the median test: the recording's medians, or
 * those of the samples rotating faster than `motionReferenceRate` where the two disagree by more
 * than the tolerances. At rest any field is steady, a magnet's as well as the earth's; a field
 * that stays the same while the sensor turns is homogeneous. When the head rests near a magnet for
 * long, the rest field is the recording's median, and only the field in motion shows it is not
 * the earth's.
 */
function fieldReference(norm: Float64Array, dip: Float64Array, gyr: Float64Array, p: OfflineHeadingParams): [number, number] {
  const n = norm.length;
  const refNorm = median(norm), refDip = median(dip);
  if (!(p.motionReferenceRate > 0)) return [refNorm, refDip];
  const th2 = p.motionReferenceRate * p.motionReferenceRate;
  const mn = new Float64Array(n), md = new Float64Array(n);
  let m = 0;
  for (let i = 0; i < n; i++) {
    const k = 3 * i;
    if (gyr[k] * gyr[k] + gyr[k + 1] * gyr[k + 1] + gyr[k + 2] * gyr[k + 2] > th2) {
      mn[m] = norm[i];
      md[m++] = dip[i];
    }
  }
  if (m < MIN_MOTION_SHARE * n) return [refNorm, refDip];
  const moveNorm = median(mn.subarray(0, m)), moveDip = median(md.subarray(0, m));
  const disagree = Math.abs(moveNorm - refNorm) > p.fieldNormTol * moveNorm || Math.abs(moveDip - refDip) > p.fieldDipTol;
  return disagree ? [moveNorm, moveDip] : [refNorm, refDip];
}

/** 1 on each row whose magnetometer value repeats the row before's (held, not a new sample). */
function heldRows(mag: Float64Array, n: number): Uint8Array {
  const held = new Uint8Array(n);
  for (let i = 1; i < n; i++) {
    const k = 3 * i;
    if (mag[k] === mag[k - 3] && mag[k + 1] === mag[k - 2] && mag[k + 2] === mag[k - 1]) held[i] = 1;
  }
  return held;
}

/** q_i ← Rz(δ) ⊗ q_i. */
function rotateHeading(q: Float64Array, i: number, delta: number): void {
  const j = 4 * i;
  const c = Math.cos(delta / 2), s = Math.sin(delta / 2);
  const w = q[j], x = q[j + 1], y = q[j + 2], z = q[j + 3];
  q[j] = c * w - s * z;
  q[j + 1] = c * x - s * y;
  q[j + 2] = c * y + s * x;
  q[j + 3] = c * z + s * w;
}

/** In place: each value becomes the mean over ±`half` samples (shorter at the ends); NaN-free input. Returns `v`. */
function centredMean(v: Float64Array, half: number): Float64Array {
  const n = v.length;
  const cum = new Float64Array(n + 1);
  for (let i = 0; i < n; i++) cum[i + 1] = cum[i] + (Number.isFinite(v[i]) ? v[i] : 0);
  for (let i = 0; i < n; i++) {
    const lo = Math.max(0, i - half), hi = Math.min(n, i + half + 1);
    v[i] = (cum[hi] - cum[lo]) / (hi - lo);
  }
  return v;
}

/** In place: clears every flag within `margin` samples of a cleared one. */
function erodeValid(ok: Uint8Array, margin: number): void {
  if (margin <= 0) return;
  const n = ok.length;
  const src = Uint8Array.from(ok);
  let last = -Infinity;
  for (let i = 0; i < n; i++) {
    if (!src[i]) last = i;
    if (i - last <= margin) ok[i] = 0;
  }
  last = Infinity;
  for (let i = n - 1; i >= 0; i--) {
    if (!src[i]) last = i;
    if (last - i <= margin) ok[i] = 0;
  }
}

function median(v: Float64Array): number {
  const s = Float64Array.from(v).sort();
  return s[s.length >> 1];
}


/** Forward pass over samples 1…n−1 (sample 0 too when starting fresh); stores q(t_i) into `out` if given. */
function runForward(filter: VqfFilter, input: SmoothInput, out: Float64Array | null): void {
  const { t, gyr, acc, length: n } = input;
  const g: Vec3 = [0, 0, 0], a: Vec3 = [0, 0, 0];
  const q: Quat = [1, 0, 0, 0];
  const fresh = out === null;
  if (fresh) {
    load(gyr, 0, 1, g); load(acc, 0, 1, a);
    filter.update(g, a, null, t[1] - t[0]);
  } else {
    out.set(filter.getQuat(q), 0);
  }
  for (let i = 1; i < n; i++) {
    load(gyr, i, 1, g); load(acc, i, 1, a);
    filter.update(g, a, null, t[i] - t[i - 1]);
    if (out) out.set(filter.getQuat(q), 4 * i);
  }
}

/** Backward pass from t_{n−1} to t_0: step t_i → t_{i−1} undoes gyro sample i and corrects with sample i−1. */
function runBackward(filter: VqfFilter, input: SmoothInput, out: Float64Array): void {
  const { t, gyr, acc, length: n } = input;
  const g: Vec3 = [0, 0, 0], a: Vec3 = [0, 0, 0];
  const q: Quat = [1, 0, 0, 0];
  out.set(filter.getQuat(q), 4 * (n - 1));
  for (let i = n - 1; i >= 1; i--) {
    load(gyr, i, -1, g); load(acc, i - 1, 1, a);
    filter.update(g, a, null, t[i] - t[i - 1]);
    out.set(filter.getQuat(q), 4 * (i - 1));
  }
}

/**
 * fwd[j..j+3] ← Rz(headingShare·ψ) ⊗ incl^½ ⊗ fwd, where back ⊗ fwd⁻¹ = incl ⊗ Rz(ψ) splits the
 * earth-frame difference into a tilt and a heading part.
 */
function blendInto(fwd: Float64Array, back: Float64Array, j: number, headingShare: number): void {
  const fw = fwd[j], fx = fwd[j + 1], fy = fwd[j + 2], fz = fwd[j + 3];
  const bw = back[j], bx = back[j + 1], by = back[j + 2], bz = back[j + 3];
  // e = back ⊗ fwd*
  let ew = bw * fw + bx * fx + by * fy + bz * fz;
  let ex = -bw * fx + bx * fw - by * fz + bz * fy;
  let ey = -bw * fy + bx * fz + by * fw - bz * fx;
  let ez = -bw * fz - bx * fy + by * fx + bz * fw;
  if (ew < 0) { ew = -ew; ex = -ex; ey = -ey; ez = -ez; }
  const hn = Math.hypot(ew, ez);
  if (!(hn > 1e-9)) return; // differ by a half turn in tilt: no meaningful average
  const hw = ew / hn, hz = ez / hn;
  // incl = e ⊗ h* (a pure tilt: z = 0), then halve its angle.
  const iw = ew * hw + ez * hz;
  const ix = ex * hw - ey * hz;
  const iy = ey * hw + ex * hz;
  const ihw = Math.sqrt((1 + iw) / 2);
  const k = 1 / (2 * ihw);
  const ax = ix * k, ay = iy * k;
  // heading share of ψ = 2·atan2(hz, hw)
  const half = headingShare * Math.atan2(hz, hw);
  const cw = Math.cos(half), cz = Math.sin(half);
  // d = Rz ⊗ incl^½ = [cw,0,0,cz] ⊗ [ihw, ax, ay, 0]
  const dw = cw * ihw, dx = cw * ax - cz * ay, dy = cw * ay + cz * ax, dz = cz * ihw;
  const w = dw * fw - dx * fx - dy * fy - dz * fz;
  const x = dw * fx + dx * fw + dy * fz - dz * fy;
  const y = dw * fy - dx * fz + dy * fw + dz * fx;
  const z = dw * fz + dx * fy - dy * fx + dz * fw;
  const nn = Math.sqrt(w * w + x * x + y * y + z * z);
  fwd[j] = w / nn; fwd[j + 1] = x / nn; fwd[j + 2] = y / nn; fwd[j + 3] = z / nn;
}

function load(src: Float64Array, i: number, sign: number, out: Vec3): void {
  out[0] = sign * src[3 * i];
  out[1] = sign * src[3 * i + 1];
  out[2] = sign * src[3 * i + 2];
}

/** The same state for time running the other way: every rate-like quantity negated. */
function reverseState(s: VqfState): VqfState {
  const neg = (v: number[]): number[] => v.map((x) => -x);
  return {
    ...s,
    rate: neg(s.rate),
    rest: {
      ...s.rest,
      gyrLp: neg(s.rest.gyrLp),
      gyrFilter: { ...s.rest.gyrFilter, z: neg(s.rest.gyrFilter.z), sum: neg(s.rest.gyrFilter.sum) },
    },
    bias: {
      ...s.bias,
      bias: neg(s.bias.bias),
      biasFilter: { ...s.bias.biasFilter, z: neg(s.bias.biasFilter.z), sum: neg(s.bias.biasFilter.sum) },
    },
  };
}
