/** `imu-bridge eval`: the dataset metric (RMSE total / heading / inclination) per trial and the mean. */
import type { Command } from 'commander';
import { SingleBar, Presets } from 'cli-progress';
import { DEFAULT_FILTER_NAME, listFilters } from '../fusion/filter-registry.js';
import { readTrial } from '../dataset/trial-reader.js';
import { synthDump } from '../dataset/synth-dump.js';
import { meanScore, scoreTrial, type ErrorScore } from '../dataset/broad-metric.js';
import { runFilter, runOffline, seriesFromDump, seriesFromTrial } from './sample-series.js';
import { scorePrediction, type PredictionScore } from './prediction-score.js';
import { checkFilterName, warnIgnoredFilter } from './fuse-command.js';
import { numberOption, UsageError, type CliIo } from './cli-io.js';

/** One evaluated trial. */
export interface TrialResult {
  trial: string;
  score: ErrorScore;
  prediction?: PredictionScore;
}

/** Options of {@link evaluateTrials}. */
export interface EvalOptions {
  filter: string;
  useMag: boolean;
  /** Score prediction at this horizon, ms. */
  predictMs?: number;
  /** Feed the filter through synthDump → decoder instead of the CSV values. */
  viaDump?: boolean;
  /** Score the offline smoother instead of `filter` (no prediction). */
  offline?: boolean;
}

/** Evaluates each trial file; `onProgress(done, total)` per trial. */
export function evaluateTrials(paths: string[], o: EvalOptions, onProgress?: (done: number) => void): { trials: TrialResult[]; mean: ErrorScore } {
  const trials: TrialResult[] = [];
  for (const path of paths) {
    const trial = readTrial(path);
    const series = o.viaDump ? seriesFromDump(synthDump(trial)) : seriesFromTrial(trial);
    if (series.n !== trial.length) throw new UsageError(`${path}: the dump decoded to ${series.n} samples, the trial has ${trial.length}`);
    if (o.offline === true) {
      trials.push({ trial: trial.name, score: scoreTrial(runOffline(series, o.useMag), trial, { sixD: !o.useMag }) });
      onProgress?.(trials.length);
      continue;
    }
    const run = runFilter(series, { filter: o.filter, useMag: o.useMag });
    const r: TrialResult = { trial: trial.name, score: scoreTrial(run.quats, trial, { sixD: !o.useMag }) };
    if (o.predictMs !== undefined) r.prediction = scorePrediction(run, trial, o.predictMs, !o.useMag);
    trials.push(r);
    onProgress?.(trials.length);
  }
  return { trials, mean: meanScore(trials.map((t) => t.score)) };
}

/** A plain-text table of the results. */
export function formatEvalTable(res: { trials: TrialResult[]; mean: ErrorScore }, predict: boolean): string {
  const head = ['trial', 'total°', 'heading°', 'incl°', 'n'];
  if (predict) head.push('pred total°', 'no-pred total°', 'removed°');
  const row = (name: string, s: ErrorScore, p?: PredictionScore): string[] => {
    const r = [name, s.total_deg.toFixed(3), s.heading_deg.toFixed(3), s.inclination_deg.toFixed(3), String(s.n)];
    if (predict && p) r.push(p.predicted.total_deg.toFixed(3), p.unpredicted.total_deg.toFixed(3), p.removed_deg.toFixed(3));
    return r;
  };
  const rows = res.trials.map((t) => row(t.trial, t.score, t.prediction));
  const mean = row('mean', res.mean);
  if (predict) {
    const ps = res.trials.map((t) => t.prediction!);
    const avg = (f: (p: PredictionScore) => number): string => (ps.reduce((a, p) => a + f(p), 0) / ps.length).toFixed(3);
    mean.push(avg((p) => p.predicted.total_deg), avg((p) => p.unpredicted.total_deg), avg((p) => p.removed_deg));
  }
  const all = [head, ...rows, mean];
  const w = head.map((_, i) => Math.max(...all.map((r) => (r[i] ?? '').length)));
  return all.map((r) => r.map((c, i) => (i === 0 ? c.padEnd(w[i]) : c.padStart(w[i]))).join('  ')).join('\n');
}

/** Adds `eval` to `program`. */
export function registerEvalCommand(program: Command, io: CliIo): void {
  program
    .command('eval')
    .description('score a filter on dataset trials (RMSE of total, heading and inclination error, degrees)')
    .argument('<trials...>', 'trial CSVs (.csv/.csv.gz)')
    .option('--filter <name>', `filter (${listFilters().map((f) => f.name).join(', ')})`, DEFAULT_FILTER_NAME)
    .option('--no-mag', 'do not use the magnetometer (6D: a constant heading offset is removed before scoring)')
    .option('--predict <ms>', 'also score prediction this far ahead (0..500 ms) against the reference that much later')
    .option('--via-dump', 'feed the filter through a synthesised raw dump and the live decoder')
    .option('--offline', 'score the offline forward/backward smoother (VQF-based) instead of --filter')
    .option('--json', 'print JSON instead of a table')
    .action((paths: string[], o: { filter: string; mag: boolean; predict?: string; viaDump?: boolean; offline?: boolean; json?: boolean }, cmd: Command) => {
      checkFilterName(o.filter);
      warnIgnoredFilter(cmd, o.offline === true, io);
      const predictMs = o.predict === undefined ? undefined : numberOption('predict', o.predict, 0, 500);
      if (o.offline === true && predictMs !== undefined) throw new UsageError('--predict scores a causal filter; it cannot be combined with --offline');
      const bar = io.isTTY && o.json !== true ? new SingleBar({ format: 'eval {bar} {value}/{total} trials', stream: process.stderr }, Presets.shades_classic) : null;
      bar?.start(paths.length, 0);
      let res: ReturnType<typeof evaluateTrials>;
      try {
        res = evaluateTrials(paths, { filter: o.filter, useMag: o.mag, predictMs, viaDump: o.viaDump === true, offline: o.offline === true }, (d) => bar?.update(d));
      } finally {
        bar?.stop();
      }
      if (o.json === true) io.out(JSON.stringify({ filter: o.filter, useMag: o.mag, ...res }, null, 2));
      else io.out(`${o.offline === true ? 'offline smoother' : o.filter}${o.mag ? '' : ' (6D)'}${o.viaDump ? ', via dump' : ''}\n${formatEvalTable(res, predictMs !== undefined)}`);
    });
}
