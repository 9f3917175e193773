/** Offline input for `fuse` and `eval`: a dump or a trial CSV as flat sample arrays, and a filter run over them. */
import { readFileSync } from 'node:fs';
import { ImuError } from '../errors.js';
import type { Quat } from '../math/quat.js';
import type { Vec3 } from '../math/vec3.js';
import { readTrial, type Trial } from '../dataset/trial-reader.js';
import type { ChunkSink } from '../dataset/synth-dump.js';
import { DeviceSession, type SessionCounters } from '../pipeline/device-session.js';
import { ClipGuard, DEFAULT_CLIP_POLICY, type ClipPolicy } from '../pipeline/clip-guard.js';
import { createFilter } from '../fusion/filter-registry.js';
import type { OrientationFilter } from '../fusion/orientation-filter.js';
import { smoothOffline } from '../fusion/offline-smoother.js';

/** n samples, SI units, sensor frame; `mag` is NaN where no new magnetometer sample came. */
export interface SampleSeries {
  n: number;
  /** s */
  t: Float64Array;
  /** s */
  dt: Float64Array;
  gyr: Float64Array;
  acc: Float64Array;
  mag: Float64Array;
  /** `ImuSample.clip` bits per sample (0 for trials). */
  clip: Uint8Array;
  /** Device sequence number per sample (u16 as sent), the row index for trials. */
  seq: Int32Array;
  /** Device flags byte per sample (protocol `flags`), 0 for trials. */
  flags: Uint8Array;
}

/** A trial as a series; like the firmware, mag is only given on rows where it changed. */
export function seriesFromTrial(trial: Trial): SampleSeries {
  const n = trial.length;
  const s = alloc(n);
  s.t.set(trial.t);
  s.gyr.set(trial.gyr);
  s.acc.set(trial.acc);
  const m = trial.mag;
  for (let i = 0; i < n; i++) {
    s.seq[i] = i;
    s.dt[i] = i > 0 ? trial.t[i] - trial.t[i - 1] : 1 / trial.rateHz;
    const k = 3 * i;
    const isNew = i === 0 || m[k] !== m[k - 3] || m[k + 1] !== m[k - 2] || m[k + 2] !== m[k - 1];
    for (let c = 0; c < 3; c++) s.mag[k + c] = isNew ? m[k + c] : NaN;
  }
  return s;
}

const DUMP_CHUNK = 4096;

/** A raw dump decoded as the live bridge decodes it (DeviceSession: stream detection, decoder, converter, device resets). */
export function seriesFromDump(buf: Uint8Array): SampleSeries {
  return seriesAndCountersFromDump(buf).series;
}

/** A raw dump as a series, with the session's counters (for `fuse`'s summary). */
export function seriesAndCountersFromDump(buf: Uint8Array): { series: SampleSeries; counters: SessionCounters } {
  // In reads of a serial port's size: the stream detector probes each chunk both ways until it knows.
  // A sample frame is ~30 wire bytes, so the capacity rarely regrows.
  return seriesFromChunks((sink) => {
    for (let i = 0; i < buf.length; i += DUMP_CHUNK) sink.push(buf.subarray(i, Math.min(buf.length, i + DUMP_CHUNK)));
  }, Math.ceil(buf.length / 30));
}

/**
 * The bytes `feed` pushes into its sink (in order, each chunk read during the call only), decoded as the live
 * bridge decodes them, as a series with the session's counters; `capacity` samples are room made
 * up front (it grows by doubling).
 */
export function seriesFromChunks(feed: (sink: ChunkSink) => void, capacity: number): { series: SampleSeries; counters: SessionCounters } {
  let s = alloc(Math.max(16, capacity));
  let n = 0;
  const session = new DeviceSession({
    sample: (x) => {
      if (n === s.n) s = grow(s, 2 * s.n);
      s.t[n] = x.t;
      s.dt[n] = x.dt;
      s.clip[n] = x.clip ?? 0;
      s.seq[n] = x.seq;
      s.flags[n] = x.flags;
      const k = 3 * n;
      const m = x.mag;
      for (let c = 0; c < 3; c++) {
        s.gyr[k + c] = x.gyr[c];
        s.acc[k + c] = x.acc[c];
        s.mag[k + c] = m === null ? NaN : m[c];
      }
      n++;
    },
    info: () => undefined,
    log: () => undefined,
    reset: () => undefined,
    text: () => undefined,
    kind: () => undefined,
  });
  feed(session);
  return { series: n === s.n ? s : grow(s, n), counters: session.counters() };
}

/** True for `.csv` / `.csv.gz` names (trials); everything else is read as a dump. */
function isTrialPath(path: string): boolean {
  return /\.csv(\.gz)?$/i.test(path);
}

/** Loads a dump or a trial (with the dump's counters), `kind` by default told by the name; `IMU_ERR_FILE` when unreadable. */
export function loadSeries(
  path: string,
  kind: 'dump' | 'trial-csv' = isTrialPath(path) ? 'trial-csv' : 'dump',
): { series: SampleSeries; trial: Trial | null; counters: SessionCounters | null } {
  if (kind === 'trial-csv') {
    const trial = readTrial(path);
    return { series: seriesFromTrial(trial), trial, counters: null };
  }
  let buf: Buffer;
  try {
    buf = readFileSync(path);
  } catch (err) {
    throw new ImuError('IMU_ERR_FILE', `cannot read dump '${path}': ${(err as Error).message}`, { path });
  }
  return { ...seriesAndCountersFromDump(buf), trial: null };
}

/** Result of a filter run: one estimate per sample. */
export interface FilterRun {
  /** `[w,x,y,z]` per sample, 4·n, sensor-to-earth ENU. */
  quats: Float64Array;
  /** Bias-removed rate per sample, rad/s, 3·n. */
  rates: Float64Array;
}

/** Runs `filter` (registry name) over the series; `onProgress(i)` every 1000 samples. */
export function runFilter(s: SampleSeries, opts: { filter: string; useMag: boolean; params?: object; clipPolicy?: ClipPolicy }, onProgress?: (i: number) => void): FilterRun {
  const run: FilterRun = { quats: new Float64Array(4 * s.n), rates: new Float64Array(3 * s.n) };
  filterLoop(createFilter(opts.filter, opts.params), new ClipGuard(opts.clipPolicy ?? DEFAULT_CLIP_POLICY), s, opts.useMag, run, onProgress ?? null);
  return run;
}

/**
 * The loop of {@link runFilter}, a function of its own: the same argument shapes on every call and
 * nothing after the loop, so the code V8 compiles for the running loop stays valid when it ends
 * (the result object built after it, never seen while the loop ran, deoptimised it at the end of
 * every trial). */
function filterLoop(f: OrientationFilter, guard: ClipGuard, s: SampleSeries, useMag: boolean, run: FilterRun, onProgress: ((i: number) => void) | null): void {
  const { quats, rates } = run;
  const g: Vec3 = [0, 0, 0];
  const a: Vec3 = [0, 0, 0];
  const m: Vec3 = [0, 0, 0];
  const q: Quat = [1, 0, 0, 0];
  const r: Vec3 = [0, 0, 0];
  for (let i = 0; i < s.n; i++) {
    const k = 3 * i;
    for (let c = 0; c < 3; c++) {
      g[c] = s.gyr[k + c];
      a[c] = s.acc[k + c];
      m[c] = s.mag[k + c];
    }
    guard.update(f, g, a, useMag && !Number.isNaN(m[0]) ? m : null, s.dt[i], s.clip[i]);
    f.getQuat(q);
    f.getRate(r);
    const k4 = 4 * i;
    quats[k4] = q[0];
    quats[k4 + 1] = q[1];
    quats[k4 + 2] = q[2];
    quats[k4 + 3] = q[3];
    rates[k] = r[0];
    rates[k + 1] = r[1];
    rates[k + 2] = r[2];
    if (onProgress !== null && i % 1000 === 0) onProgress(i);
  }
}

/** The magnetometer held between new samples (smoothers want a value on every row); NaN before the first. */
function heldMag(s: SampleSeries): Float64Array {
  const out = new Float64Array(s.mag);
  for (let k = 3; k < out.length; k++) if (Number.isNaN(out[k])) out[k] = out[k - 3];
  return out;
}

/** The offline smoother (VQF forward/backward) over the series: 4·n quaternions. */
export function runOffline(s: SampleSeries, useMag: boolean): Float64Array {
  return smoothOffline({ t: s.t, gyr: s.gyr, acc: s.acc, mag: heldMag(s), length: s.n }, { useMag });
}

/** A copy of the first min(n, s.n) samples of `s` in a series of length n. */
function grow(s: SampleSeries, n: number): SampleSeries {
  const r = alloc(n);
  const m = Math.min(n, s.n);
  r.t.set(s.t.subarray(0, m));
  r.dt.set(s.dt.subarray(0, m));
  r.gyr.set(s.gyr.subarray(0, 3 * m));
  r.acc.set(s.acc.subarray(0, 3 * m));
  r.mag.set(s.mag.subarray(0, 3 * m));
  r.clip.set(s.clip.subarray(0, m));
  r.seq.set(s.seq.subarray(0, m));
  r.flags.set(s.flags.subarray(0, m));
  return r;
}

function alloc(n: number): SampleSeries {
  return { n, t: new Float64Array(n), dt: new Float64Array(n), gyr: new Float64Array(3 * n), acc: new Float64Array(3 * n), mag: new Float64Array(3 * n), clip: new Uint8Array(n), seq: new Int32Array(n), flags: new Uint8Array(n) };
}
