/**
 * Scoring of a filter on dataset trials, shared by `imu-bridge eval` and the accuracy regression
 * test so that the figure in the docs is the figure the test protects. By default a trial is fed
 * as the device would send it: synthesised into the dump our firmware sends at its default ranges
 * (quantised, clipped where the motion exceeds them, magnetometer at its own rate) and read back
 * through the live decoder and unit converter. The CSV path feeds the recorded values directly.
 */
import { readFileSync } from 'node:fs';
import { ImuError } from '../errors.js';
import { readTrial, type Trial } from '../dataset/trial-reader.js';
import { synthDumpChunks, type ChunkSink, type SynthDumpOptions } from '../dataset/synth-dump.js';
import type { ClipPolicy } from '../pipeline/clip-guard.js';
import { meanScore, scoreTrial, type ErrorScore } from '../dataset/broad-metric.js';
import { runFilter, runOffline, seriesFromChunks, seriesFromTrial, type SampleSeries } from './sample-series.js';
import { scorePrediction, type PredictionScore } from './prediction-score.js';

/** How a trial reaches the filter. */
type TrialFeed = 'device' | 'csv';

/** One evaluated trial. */
export interface TrialResult {
  trial: string;
  score: ErrorScore;
  prediction?: PredictionScore;
}

/** Options of {@link evaluateTrial}. */
export interface EvalOptions {
  /** Filter (registry name). */
  filter: string;
  /** Feed the magnetometer (9D); false scores 6D. */
  useMag: boolean;
  /** 'device' (default): through the firmware's dump and the live decoder; 'csv': the recorded values. */
  feed?: TrialFeed;
  /** Score prediction at this horizon, ms. */
  predictMs?: number;
  /** Score the offline smoother instead of `filter` (no prediction). */
  offline?: boolean;
  /** Device feed: the ranges the dump is synthesised at; default the firmware's. */
  ranges?: Pick<SynthDumpOptions, 'accelFsG' | 'gyroFsDps'>;
  /** What the filter gets for a clipped sample; default clip-guard's. */
  clipPolicy?: ClipPolicy;
}

/** The trial as the filter gets it under `feed` (device: at `ranges`); throws when the dump does not decode to one sample per row. */
export function trialSeries(trial: Trial, feed: TrialFeed = 'device', ranges: EvalOptions['ranges'] = {}): SampleSeries {
  // The device feed is decoded as it is synthesised, a serial read at a time: no whole dump is held.
  if (feed === 'csv') return seriesFromTrial(trial);
  return checkedSeries(seriesFromChunks((sink) => synthDumpChunks(trial, ranges, sink), trial.length).series, trial);
}

/** `series` when it has one sample per row of `trial`, else `IMU_ERR_BAD_TRIAL`. */
function checkedSeries(series: SampleSeries, trial: Pick<Trial, 'name' | 'length'>): SampleSeries {
  if (series.n !== trial.length) throw new ImuError('IMU_ERR_BAD_TRIAL', `${trial.name}: the dump decoded to ${series.n} samples, the trial has ${trial.length}`, { trial: trial.name });
  return series;
}

/**
 * A trial read and, for the device feed, synthesised into the device's dump: the first half of
 * {@link evaluateTrial}, for a thread of its own. The dump is decoded by the scoring thread
 * ({@link evaluatePrepared}): reading, parsing and synthesising cost about what decoding, filtering
 * and scoring do, so the two threads of a two-core pipeline are busy alike (decoded by the reading
 * thread, it was the critical path, the scoring thread idle a third of the time).
 */
export interface PreparedTrial {
  trial: TrialReference;
  /** The CSV feed: the series the filter gets ({@link trialSeries}). */
  series?: SampleSeries;
  /** The device feed: the dump's bytes, in the pieces {@link synthDumpChunks} handed on (`pieceEnds`: where each ends), decoded as they are when fed one by one. */
  dump?: { bytes: Uint8Array; pieceEnds: Int32Array };
}

/**
 * What scoring reads of a trial: its name, times (prediction), reference and scored rows. Not its
 * IMU columns, which the series holds as the filter gets them: a prepared trial is copied to the
 * scoring thread, and those three arrays were a third of the bytes copied.
 */
type TrialReference = Pick<Trial, 'name' | 'length' | 't' | 'quat' | 'movement'>;

/** Reads the trial at `path` and, for `o.feed`, makes its series (CSV) or its dump (device; see {@link PreparedTrial}). */
export function prepareTrial(path: string, o: Pick<EvalOptions, 'feed' | 'ranges'>): PreparedTrial {
  const trial = readTrial(path);
  const ref: TrialReference = { name: trial.name, length: trial.length, t: trial.t, quat: trial.quat, movement: trial.movement };
  if (o.feed === 'csv') return { trial: ref, series: seriesFromTrial(trial) };
  const dump = new DumpPieces(trial.length);
  synthDumpChunks(trial, o.ranges ?? {}, dump);
  return { trial: ref, dump: dump.finish() };
}

/** Bytes a sample frame takes on the wire, about (for the first capacity of a dump; it grows when short). */
const DUMP_BYTES_PER_ROW = 32;

/** Collects a dump's pieces into one buffer, with where each piece ends. */
class DumpPieces implements ChunkSink {
  private bytes: Uint8Array;
  private ends: Int32Array;
  private length = 0;
  private count = 0;

  constructor(rows: number) {
    this.bytes = new Uint8Array(Math.max(4096, rows * DUMP_BYTES_PER_ROW));
    this.ends = new Int32Array(Math.max(16, Math.ceil(this.bytes.length / 2048)));
  }

  push(piece: Uint8Array): void {
    const end = this.length + piece.length;
    if (end > this.bytes.length) this.bytes = grownBytes(this.bytes, end);
    if (this.count === this.ends.length) this.ends = grownEnds(this.ends);
    this.bytes.set(piece, this.length);
    this.length = end;
    this.ends[this.count++] = end;
  }

  /** The dump, trimmed (a posted view would copy its whole buffer). */
  finish(): { bytes: Uint8Array; pieceEnds: Int32Array } {
    return { bytes: this.bytes.slice(0, this.length), pieceEnds: this.ends.slice(0, this.count) };
  }
}

/** `a`'s bytes in a buffer of at least `need` bytes (doubling). */
function grownBytes(a: Uint8Array, need: number): Uint8Array {
  const r = new Uint8Array(Math.max(need, 2 * a.length));
  r.set(a);
  return r;
}

/** `a` in an array of twice the room. */
function grownEnds(a: Int32Array): Int32Array {
  const r = new Int32Array(2 * a.length);
  r.set(a);
  return r;
}

/** Feeds the dump's pieces to `sink` one by one, as synthesised. */
function pushPieces(sink: ChunkSink, bytes: Uint8Array, pieceEnds: Int32Array): void {
  let start = 0;
  for (let i = 0; i < pieceEnds.length; i++) {
    const end = pieceEnds[i];
    sink.push(bytes.subarray(start, end));
    start = end;
  }
}

/** Scores a {@link prepareTrial} result as {@link evaluateTrial} scores the trial (decoding its dump first). */
export function evaluatePrepared(p: PreparedTrial, o: EvalOptions): TrialResult {
  const d = p.dump;
  const series = d === undefined ? p.series! : checkedSeries(seriesFromChunks((sink) => pushPieces(sink, d.bytes, d.pieceEnds), p.trial.length).series, p.trial);
  return scoreSeries(p.trial, o, series);
}

/** Scores one trial (RMSE total/heading/inclination, degrees); `series` if already made by {@link trialSeries} for `o.feed`. */
export function evaluateTrial(trial: Trial, o: EvalOptions, series: SampleSeries = trialSeries(trial, o.feed, o.ranges)): TrialResult {
  return scoreSeries(trial, o, series);
}

/** {@link evaluateTrial} of the trial whose series the filter gets is `series`. */
function scoreSeries(trial: TrialReference, o: EvalOptions, series: SampleSeries): TrialResult {
  const sixD = !o.useMag;
  if (o.offline === true) return { trial: trial.name, score: scoreTrial(runOffline(series, o.useMag), trial, { sixD }) };
  const run = runFilter(series, { filter: o.filter, useMag: o.useMag, clipPolicy: o.clipPolicy });
  const r: TrialResult = { trial: trial.name, score: scoreTrial(run.quats, trial, { sixD }) };
  if (o.predictMs !== undefined) r.prediction = scorePrediction(run, trial, o.predictMs, sixD);
  return r;
}

/** Evaluates each trial file; `onProgress(done)` per trial. */
export function evaluateTrials(paths: string[], o: EvalOptions, onProgress?: (done: number) => void): { trials: TrialResult[]; mean: ErrorScore } {
  const trials: TrialResult[] = [];
  for (const path of paths) {
    trials.push(evaluateTrial(readTrial(path), o));
    onProgress?.(trials.length);
  }
  return { trials, mean: meanScore(trials.map((t) => t.score)) };
}

/** A baseline's score of one trial, degrees. */
export interface BaselineScore {
  total: number;
  heading: number;
  inclination: number;
}

/** Baseline scores per mode and trial: `{"9d": {trial: {total, heading, inclination}}, "6d": {...}}` (keys case-insensitive). */
interface Baseline {
  /** Free text from the file's `source`, '' if none. */
  source: string;
  modes: { '9d': Map<string, BaselineScore>; '6d': Map<string, BaselineScore> };
}

/** Reads a baseline file; `IMU_ERR_FILE` when unreadable or not in the format. */
export function readBaseline(path: string): Baseline {
  let json: unknown;
  try {
    json = JSON.parse(readFileSync(path, 'utf8'));
  } catch (err) {
    throw new ImuError('IMU_ERR_FILE', `cannot read baseline '${path}': ${(err as Error).message}`, { path });
  }
  const bad = (why: string): ImuError => new ImuError('IMU_ERR_FILE', `baseline '${path}': ${why}`, { path });
  if (json === null || typeof json !== 'object' || Array.isArray(json)) throw bad('expected an object {"9d": {...}, "6d": {...}}');
  const out: Baseline = { source: '', modes: { '9d': new Map(), '6d': new Map() } };
  for (const [key, value] of Object.entries(json)) {
    const mode = key.toLowerCase();
    if (mode === 'source') {
      out.source = String(value);
      continue;
    }
    if (mode !== '9d' && mode !== '6d') continue;
    if (value === null || typeof value !== 'object') throw bad(`"${key}" must map trial names to scores`);
    for (const [trial, s] of Object.entries(value as Record<string, unknown>)) {
      const r = s as Record<string, unknown> | null;
      const ok = r !== null && typeof r === 'object' && ['total', 'heading', 'inclination'].every((f) => typeof r[f] === 'number' && Number.isFinite(r[f]));
      if (!ok) throw bad(`"${key}".${trial} needs finite total, heading and inclination (degrees)`);
      out.modes[mode].set(trial, { total: r.total as number, heading: r.heading as number, inclination: r.inclination as number });
    }
  }
  if (out.modes['9d'].size === 0 && out.modes['6d'].size === 0) throw bad('no "9d" or "6d" scores');
  return out;
}
