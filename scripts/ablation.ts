/**
 * Ablation of VQF's deviations from the reference: each deviation switched off (or on) alone from
 * the defaults, scored on the dev trials and the synthetic sets by group, beside the reference
 * VQF's scores (data/baselines/vqf-reference.json). Prints the markdown table of docs/fusion.md.
 *
 *   npx tsx scripts/ablation.ts [--product] [--only NAME,...] [--trials]
 *
 * The synthetic trials are made in memory (server/src/dataset/augment.ts). `--product` feeds every
 * trial through the device's dump and decoder (slower); by default rows as the firmware would send
 * them (magnetometer on rows where it changed).
 */
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { readTrial, type Trial } from '../server/src/dataset/trial-reader.js';
import { augmentTrial, SYNTHETIC_BASE_TRIALS, SYNTHETIC_CASES, type SyntheticCase } from '../server/src/dataset/augment.js';
import { scoreTrial } from '../server/src/dataset/broad-metric.js';
import { synthDump } from '../server/src/dataset/synth-dump.js';
import { runFilter, seriesFromDump, seriesFromTrial } from '../server/src/cli/sample-series.js';
import { DEFAULT_VQF_PARAMS, REFERENCE_VQF_PARAMS, type VqfParams } from '../server/src/fusion/vqf-filter.js';

const root = join(import.meta.dirname, '..');
const args = process.argv.slice(2);
const product = args.includes('--product');
const perTrial = args.includes('--trials');
const onlyArg = args.indexOf('--only');
const only = onlyArg >= 0 ? args[onlyArg + 1].split(',') : null;

interface Config { name: string; about: string; params: Partial<VqfParams>; sixD?: boolean }

/** Each deviation undone alone, plus the reference set and the defaults. */
export const CONFIGS: Config[] = [
  { name: 'default', about: 'all defaults', params: {} },
  { name: 'reference', about: 'every deviation off (REFERENCE_VQF_PARAMS)', params: REFERENCE_VQF_PARAMS },
  { name: '-graded', about: 'magGradedTrust off (binary VQF rejection)', params: { magGradedTrust: false } },
  { name: '-headingCheck', about: 'graded, without the heading-steadiness term', params: { magTrustHeadingSigma: 0 } },
  { name: '-unverified', about: 'graded, an unverified reference gets no reduced gain', params: { magTrustUnverifiedGain: 0 } },
  { name: '-muteFromStart', about: 'magMuteFromStart off', params: { magMuteFromStart: false } },
  { name: '-firstFieldNoRot', about: 'magFirstFieldWithoutRotation off', params: { magFirstFieldWithoutRotation: false } },
  { name: 'sigmaMotion0.1', about: 'biasSigmaMotion 0.1 (VQF)', params: { biasSigmaMotion: 0.1 } },
  { name: '-hold', about: 'magHoldTime 0 (VQF)', params: { magHoldTime: 0 } },
  { name: '-hardIron', about: 'magHardIronTau 0 (no online hard-iron fit, VQF)', params: { magHardIronTau: 0 } },
  { name: '-spreadKnown', about: 'magHardIronMinSpreadKnown 0 (an offset appearing later is accepted from any rotation)', params: { magHardIronMinSpreadKnown: 0 } },
  { name: '+keepSameFieldHeading', about: 'magHardIronKeepSameFieldHeading on (a new offset restarts the heading only when the fitted field differs from the unverified reference)', params: { magHardIronKeepSameFieldHeading: true } },
  { name: '-gyroScale', about: 'gyroScaleEstEnabled off (no online gyro scale estimate, VQF)', params: { gyroScaleEstEnabled: false } },
  { name: '6D default', about: '6D, defaults', params: {}, sixD: true },
  { name: '6D -gyroScale', about: '6D, gyroScaleEstEnabled off (VQF)', params: { gyroScaleEstEnabled: false }, sixD: true },
  { name: '6D sigmaMotion0.06', about: '6D, biasSigmaMotion6D 0.06 (the 9D value)', params: { biasSigmaMotion6D: 0.06 }, sixD: true },
  { name: '6D reference', about: '6D, REFERENCE_VQF_PARAMS', params: REFERENCE_VQF_PARAMS, sixD: true },
];

const baseline = JSON.parse(readFileSync(join(root, 'data', 'baselines', 'vqf-reference.json'), 'utf8')) as Record<'9D' | '6D', Record<string, { total: number; inclination: number }>>;

const dev = readdirTrials();
function readdirTrials(): Trial[] {
  const names = ['02_undisturbed_slow_rotation_B', '05_undisturbed_slow_rotation_with_breaks_B', '07_undisturbed_fast_rotation_B',
    '11_undisturbed_slow_translation_B', '16_undisturbed_fast_translation_B', '21_undisturbed_fast_combined', '25_disturbed_tapping_B',
    '27_disturbed_phone_vibration_B', '30_disturbed_stationary_magnet_C', '33_disturbed_attached_magnet_2cm'];
  return names.map((n) => readTrial(join(root, 'data', 'broad', `${n}.csv.gz`)));
}

function group(c: SyntheticCase): string {
  if (c.kind === 'offset') return c.fromFraction === 0 ? 'offset from start' : 'offset from half';
  if (c.kind === 'softIron') return 'soft iron';
  if (c.kind === 'dipole') return 'room dipole';
  return 'noise, gyro offset';
}
const DEV_GROUPS: Record<string, string> = { '02': 'undisturbed', '05': 'undisturbed', '07': 'undisturbed', '11': 'undisturbed', '16': 'undisturbed', '21': 'undisturbed', '25': 'tapping, vibration', '27': 'tapping, vibration', '30': 'magnets', '33': 'magnets' };

interface Item { trial: Trial; group: string; set: 'dev' | 'synthetic' }
const items: Item[] = dev.map((t) => ({ trial: t, group: DEV_GROUPS[t.name.slice(0, 2)], set: 'dev' as const }));
for (const name of SYNTHETIC_BASE_TRIALS) {
  const base = dev.find((t) => t.name === name)!;
  for (const c of SYNTHETIC_CASES) items.push({ trial: augmentTrial(base, c), group: group(c), set: 'synthetic' });
}
const series = items.map((it) => (product ? seriesFromDump(synthDump(it.trial)) : seriesFromTrial(it.trial)));

const groups = [...new Set(items.map((i) => `${i.set}: ${i.group}`))];
const header = ['config', ...groups.map((g) => g.replace('synthetic: ', 'syn: ')), 'dev mean', 'syn mean', 'trials > VQF+0.3°', 'worst vs VQF (trial)'];
const rows: string[][] = [];
for (const cfg of CONFIGS) {
  if (only && !only.includes(cfg.name)) continue;
  const key = cfg.sixD ? '6D' : '9D';
  const scores = items.map((it, i) => {
    const run = runFilter(series[i], { filter: 'vqf', useMag: !cfg.sixD, params: { ...DEFAULT_VQF_PARAMS, ...cfg.params } });
    const s = scoreTrial(run.quats, it.trial, { sixD: cfg.sixD === true });
    return cfg.sixD ? s.inclination_deg : s.total_deg;
  });
  const mean = (f: (it: Item) => boolean): number => {
    const v = scores.filter((_, i) => f(items[i]));
    return v.reduce((a, b) => a + b, 0) / v.length;
  };
  let worst = -Infinity, worstName = '', over = 0, compared = 0;
  items.forEach((it, i) => {
    const b = baseline[key][it.trial.name];
    if (!b) return;
    const d = scores[i] - (cfg.sixD ? b.inclination : b.total);
    compared++;
    if (d > 0.3) over++;
    if (d > worst) { worst = d; worstName = it.trial.name; }
  });
  rows.push([cfg.name, ...groups.map((g) => mean((it) => `${it.set}: ${it.group}` === g).toFixed(3)), mean((it) => it.set === 'dev').toFixed(3),
    mean((it) => it.set === 'synthetic').toFixed(3), `${over} of ${compared}`, `${worst >= 0 ? '+' : ''}${worst.toFixed(2)} (${worstName})`]);
  if (perTrial) items.forEach((it, i) => {
    const b = baseline[key][it.trial.name];
    console.log(`${cfg.name}\t${it.trial.name}\t${scores[i].toFixed(3)}\t${b ? (cfg.sixD ? b.inclination : b.total).toFixed(3) : '-'}`);
  });
  process.stderr.write(`${cfg.name} done\n`);
}
// Reference VQF itself (from the baseline file).
for (const key of ['9D', '6D'] as const) {
  const v = (it: Item): number => (key === '9D' ? baseline[key][it.trial.name]?.total : baseline[key][it.trial.name]?.inclination) ?? NaN;
  const mean = (f: (it: Item) => boolean): number => {
    const xs = items.filter(f).map(v);
    return xs.reduce((a, b) => a + b, 0) / xs.length;
  };
  rows.push([`VQF package ${key}`, ...groups.map((g) => mean((it) => `${it.set}: ${it.group}` === g).toFixed(3)), mean((it) => it.set === 'dev').toFixed(3), mean((it) => it.set === 'synthetic').toFixed(3), '', '']);
}
console.log(`| ${header.join(' | ')} |\n|${header.map(() => ' --- ').join('|')}|`);
for (const r of rows) console.log(`| ${r.join(' | ')} |`);
console.log(`\n9D rows: mean total error, deg; 6D rows: mean inclination error, deg. ${product ? 'Product path (dump → decoder).' : 'Rows as the firmware sends them.'}`);
