/**
 * Offline (non-causal) orientation for recordings: VQF run forward, then backward in time, then
 * forward again, and the last two passes blended. Running backward means feeding the negated gyro
 * in reverse order; a filter state is turned around by negating everything that holds the rate
 * (bias, rate low-passes). Each of the two blended passes starts from the other direction's
 * converged end state (bias, heading, field reference), and their lags — low-pass and heading
 * time constants — point in opposite directions, so the average cancels most of them.
 */
import { VqfFilter, type VqfParams, type VqfState } from './vqf-filter.js';
import type { Quat } from '../math/quat.js';
import type { Vec3 } from '../math/vec3.js';
import { checkOption } from '../errors.js';

/** Samples to smooth: `t` s, `gyr` rad/s, `acc` m/s², `mag` µT, vectors 3·n interleaved. */
export interface SmoothInput {
  t: Float64Array;
  gyr: Float64Array;
  acc: Float64Array;
  mag: Float64Array;
  length: number;
}

/** Options of {@link smoothOffline}. */
export interface SmoothOptions {
  /** Use the magnetometer (9D); false gives a 6D estimate. */
  useMag: boolean;
  /** VQF parameters for all passes (defaults: {@link DEFAULT_VQF_PARAMS}). */
  params?: Partial<VqfParams>;
}

/** Smoothed sensor-to-earth orientation per sample, `[w,x,y,z]` × n (ENU). */
export function smoothOffline(input: SmoothInput, opts: SmoothOptions): Float64Array {
  const n = input.length;
  checkOption(Number.isInteger(n) && n >= 2, 'length', 'needs at least two samples');
  checkOption(input.t.length >= n && input.gyr.length >= 3 * n && input.acc.length >= 3 * n && input.mag.length >= 3 * n, 'input', 'arrays shorter than length');
  const filter = new VqfFilter(opts.params);
  const useMag = opts.useMag;

  // Pass 1: forward from scratch, only to reach a converged end state.
  runForward(filter, input, useMag, null);
  // Pass 2: backward from that end state.
  const back = new Float64Array(4 * n);
  filter.setState(reverseState(filter.getState()));
  runBackward(filter, input, useMag, back);
  // Pass 3: forward again from the backward pass's start-of-recording state.
  const fwd = new Float64Array(4 * n);
  filter.setState(reverseState(filter.getState()));
  runForward(filter, input, useMag, fwd);

  // Blend: half of the tilt difference always; half of the heading difference only without mag.
  const headingShare = useMag ? 0 : 0.5;
  for (let i = 0; i < n; i++) {
    const j = 4 * i;
    blendInto(fwd, back, j, headingShare);
  }
  return fwd;
}

/** Forward pass over samples 1…n−1 (sample 0 too when starting fresh); stores q(t_i) into `out` if given. */
function runForward(filter: VqfFilter, input: SmoothInput, useMag: boolean, out: Float64Array | null): void {
  const { t, gyr, acc, mag, length: n } = input;
  const g: Vec3 = [0, 0, 0], a: Vec3 = [0, 0, 0], m: Vec3 = [0, 0, 0];
  const q: Quat = [1, 0, 0, 0];
  const fresh = out === null;
  if (fresh) {
    load(gyr, 0, 1, g); load(acc, 0, 1, a); load(mag, 0, 1, m);
    filter.update(g, a, useMag ? m : null, t[1] - t[0]);
  } else {
    out.set(filter.getQuat(q), 0);
  }
  for (let i = 1; i < n; i++) {
    load(gyr, i, 1, g); load(acc, i, 1, a); load(mag, i, 1, m);
    filter.update(g, a, useMag ? m : null, t[i] - t[i - 1]);
    if (out) out.set(filter.getQuat(q), 4 * i);
  }
}

/** Backward pass from t_{n−1} to t_0: step t_i → t_{i−1} undoes gyro sample i and corrects with sample i−1. */
function runBackward(filter: VqfFilter, input: SmoothInput, useMag: boolean, out: Float64Array): void {
  const { t, gyr, acc, mag, length: n } = input;
  const g: Vec3 = [0, 0, 0], a: Vec3 = [0, 0, 0], m: Vec3 = [0, 0, 0];
  const q: Quat = [1, 0, 0, 0];
  out.set(filter.getQuat(q), 4 * (n - 1));
  for (let i = n - 1; i >= 1; i--) {
    load(gyr, i, -1, g); load(acc, i - 1, 1, a); load(mag, i - 1, 1, m);
    filter.update(g, a, useMag ? m : null, t[i] - t[i - 1]);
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
