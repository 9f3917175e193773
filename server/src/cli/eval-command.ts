/** `imu-bridge eval`: the dataset metric (RMSE total / heading / inclination) per trial and the mean, optionally beside a baseline. */
import type { Command } from 'commander';
import { SingleBar, Presets } from 'cli-progress';
import { DEFAULT_FILTER_NAME, listFilters } from '../fusion/filter-registry.js';
import type { ErrorScore } from '../dataset/broad-metric.js';
import type { PredictionScore } from './prediction-score.js';
import type { BaselineScore, TrialResult } from './trial-evaluation.js';
import { evaluateTrialsParallel } from './trial-pool.js';
import { checkFilterName, warnIgnoredFilter } from './fuse-command.js';
import { choiceOption, numberOption, UsageError, type CliIo } from './cli-io.js';
import { checkInputFile } from './input-file-check.js';
import { addRangeOptions, rangeOptions } from './synth-command.js';
import { CLIP_POLICIES, DEFAULT_CLIP_POLICY, type ClipPolicy } from '../pipeline/clip-guard.js';

/**
 * Largest excess over a baseline score that is not flagged, degrees: the baseline files keep four
 * decimals, so a smaller difference is their rounding, not a worse filter.
 */
const BASELINE_ROUNDING_DEG = 5e-5;

/** A trial beside its baseline score: `delta` = ours − baseline (total, degrees); `worse` when > {@link BASELINE_ROUNDING_DEG}. */
interface BaselineComparison {
  baseline: BaselineScore | null;
  delta_total_deg: number | null;
  worse: boolean;
}

/** Compares each trial with the baseline scores (`null` where the baseline lacks the trial). */
function compareWithBaseline(trials: TrialResult[], scores: Map<string, BaselineScore>): BaselineComparison[] {
  return trials.map((t) => {
    const b = scores.get(t.trial) ?? null;
    const delta = b === null ? null : t.score.total_deg - b.total;
    return { baseline: b, delta_total_deg: delta, worse: delta !== null && delta > BASELINE_ROUNDING_DEG };
  });
}

/** A plain-text table of the results (with baseline columns and a `worse` flag when `cmp` is given). */
function formatEvalTable(res: { trials: TrialResult[]; mean: ErrorScore }, predict: boolean, cmp?: BaselineComparison[]): string {
  const head = ['trial', 'total°', 'heading°', 'incl°', 'n'];
  if (predict) head.push('pred total°', 'no-pred total°', 'removed°');
  if (cmp) head.push('base total°', 'base head°', 'base incl°', 'Δtotal°', '');
  const f3 = (x: number): string => x.toFixed(3);
  const row = (name: string, s: ErrorScore, p?: PredictionScore, c?: BaselineComparison): string[] => {
    const r = [name, f3(s.total_deg), f3(s.heading_deg), f3(s.inclination_deg), String(s.n)];
    if (predict && p) r.push(f3(p.predicted.total_deg), f3(p.unpredicted.total_deg), f3(p.removed_deg));
    if (c) {
      const b = c.baseline;
      r.push(b ? f3(b.total) : '-', b ? f3(b.heading) : '-', b ? f3(b.inclination) : '-', c.delta_total_deg === null ? '-' : `${c.delta_total_deg > 0 ? '+' : ''}${f3(c.delta_total_deg)}`, c.worse ? 'WORSE' : '');
    }
    return r;
  };
  const rows = res.trials.map((t, i) => row(t.trial, t.score, t.prediction, cmp?.[i]));
  const mean = row('mean', res.mean);
  if (predict) {
    const ps = res.trials.map((t) => t.prediction!);
    const avg = (f: (p: PredictionScore) => number): string => f3(ps.reduce((a, p) => a + f(p), 0) / ps.length);
    mean.push(avg((p) => p.predicted.total_deg), avg((p) => p.unpredicted.total_deg), avg((p) => p.removed_deg));
  }
  if (cmp) {
    const have = cmp.filter((c) => c.baseline !== null);
    const avg = (f: (b: BaselineScore) => number): string => (have.length === cmp.length ? f3(have.reduce((a, c) => a + f(c.baseline!), 0) / have.length) : '-');
    const d = have.length === cmp.length ? res.mean.total_deg - have.reduce((a, c) => a + c.baseline!.total, 0) / have.length : null;
    mean.push(avg((b) => b.total), avg((b) => b.heading), avg((b) => b.inclination), d === null ? '-' : `${d > 0 ? '+' : ''}${f3(d)}`, d !== null && d > BASELINE_ROUNDING_DEG ? 'WORSE' : '');
  }
  const all = [head, ...rows, mean];
  const w = head.map((_, i) => Math.max(...all.map((r) => (r[i] ?? '').length)));
  const lines = all.map((r) => r.map((c, i) => (i === 0 ? c.padEnd(w[i]) : c.padStart(w[i]))).join('  ').trimEnd());
  if (cmp) {
    const worse = cmp.map((c, i) => ({ c, t: res.trials[i].trial })).filter((x) => x.c.worse);
    const missing = cmp.filter((c) => c.baseline === null).length;
    lines.push(
      worse.length === 0
        ? `no trial worse than the baseline${missing > 0 ? ` (${missing} not in the baseline)` : ''}`
        : `${worse.length} of ${cmp.length} trials worse than the baseline (largest +${f3(Math.max(...worse.map((x) => x.c.delta_total_deg!)))}°): ${worse.map((x) => x.t).join(', ')}`,
    );
  }
  return lines.join('\n');
}

/** Adds `eval` to `program`. */
export function registerEvalCommand(program: Command, io: CliIo): void {
  const command = program
    .command('eval')
    .description('score a filter on dataset trials fed as the device sends them (RMSE of total, heading and inclination error, degrees)')
    .argument('<trials...>', 'trial CSVs (.csv/.csv.gz)')
    .option('--filter <name>', `filter (${listFilters().map((f) => f.name).join(', ')})`, DEFAULT_FILTER_NAME)
    .option('--no-mag', 'do not use the magnetometer (6D: a constant heading offset is removed before scoring)')
    .option('--predict <ms>', 'also score prediction this far ahead (0..500 ms) against the reference that much later')
    .option('--csv', "feed the CSV values directly instead of the device's dump through the live decoder")
    .option('--baseline <file>', 'print each trial beside these scores (JSON {"9d": {trial: {total, heading, inclination}}, "6d": ...}, degrees) and flag the trials scored worse')
    .option('--offline', 'score the offline forward/backward smoother (VQF-based) instead of --filter')
    .option('--json', 'print JSON instead of a table')
    .option('--jobs <n>', 'score trials on this many threads, the main one and workers (default: one per core; 1 scores them in the main thread alone)')
    .option('--clip-policy <policy>', `what the filter gets for a sample at full scale (${CLIP_POLICIES.join(', ')}; docs/fusion.md)`, DEFAULT_CLIP_POLICY);
  addRangeOptions(command).action(
    async (paths: string[], o: { filter: string; mag: boolean; predict?: string; csv?: boolean; baseline?: string; offline?: boolean; json?: boolean; jobs?: string; clipPolicy: string; accelFs: string; gyroFs: string }, cmd: Command) => {
      checkFilterName(o.filter);
      const clipPolicy: ClipPolicy = choiceOption('clip-policy', o.clipPolicy, CLIP_POLICIES);
      const ranges = rangeOptions(o);
      warnIgnoredFilter(cmd, o.offline === true, io);
      for (const p of paths) checkInputFile(p, 'eval', ['trial-csv'], 'trial');
      const predictMs = o.predict === undefined ? undefined : numberOption('predict', o.predict, 0, 500);
      const jobs = o.jobs === undefined ? 0 : numberOption('jobs', o.jobs, 1, 256, true);
      if (o.offline === true && predictMs !== undefined) throw new UsageError('--predict scores a causal filter; it cannot be combined with --offline');
      // Loaded only here: with worker threads this thread never scores, so it need not load the scoring code.
      const baseline = o.baseline === undefined ? null : (await import('./trial-evaluation.js')).readBaseline(o.baseline);
      const bar = io.isTTY && o.json !== true ? new SingleBar({ format: 'eval {bar} {value}/{total} trials', stream: process.stderr }, Presets.shades_classic) : null;
      bar?.start(paths.length, 0);
      let res: Awaited<ReturnType<typeof evaluateTrialsParallel>>;
      const feed = o.csv === true ? 'csv' : 'device';
      try {
        res = await evaluateTrialsParallel(paths, { filter: o.filter, useMag: o.mag, predictMs, feed, offline: o.offline === true, ranges, clipPolicy }, jobs, (d) => bar?.update(d));
      } finally {
        bar?.stop();
      }
      const cmp = baseline === null ? undefined : compareWithBaseline(res.trials, baseline.modes[o.mag ? '9d' : '6d']);
      if (o.json === true) {
        const trials = res.trials.map((t, i) => (cmp ? { ...t, ...cmp[i] } : t));
        io.out(JSON.stringify({ filter: o.filter, useMag: o.mag, feed, ...(feed === 'device' ? { ranges } : {}), clipPolicy, ...(baseline ? { baseline: { file: o.baseline, source: baseline.source } } : {}), trials, mean: res.mean }, null, 2));
        return;
      }
      const device = `as the device sends it${ranges.accelFsG !== 16 || ranges.gyroFsDps !== 2000 ? ` at ±${ranges.accelFsG} g, ±${ranges.gyroFsDps} °/s` : ''}`;
      const what = `${o.offline === true ? 'offline smoother' : o.filter}${o.mag ? '' : ' (6D)'}, ${feed === 'csv' ? 'CSV values' : device}${clipPolicy === DEFAULT_CLIP_POLICY ? '' : `, clip policy ${clipPolicy}`}`;
      const base = baseline === null ? '' : `, beside ${o.baseline}${baseline.source ? ` (${baseline.source})` : ''}`;
      io.out(`${what}${base}\n${formatEvalTable(res, predictMs !== undefined, cmp)}`);
    },
  );
}
