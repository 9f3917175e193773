import { describe, it, expect } from 'vitest';
import { mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { gunzipSync } from 'node:zlib';
import { join } from 'node:path';
import { runCli, EXIT_OK, EXIT_RUNTIME, EXIT_USAGE } from '../../server/src/cli/main.js';
import { readTrial } from '../../server/src/dataset/trial-reader.js';
import { scoreTrial } from '../../server/src/dataset/broad-metric.js';
import { bufferIo } from './helpers.js';

const TRIAL = 'data/broad/02_undisturbed_slow_rotation_B.csv.gz';
const dir = mkdtempSync(join(tmpdir(), 'imu-cli-'));

function readEstimates(path: string): Float64Array {
  const lines = readFileSync(path, 'utf8').trim().split('\n');
  expect(lines[0]).toBe('t,w,x,y,z');
  const q = new Float64Array(4 * (lines.length - 1));
  lines.slice(1).forEach((l, i) => l.split(',').slice(1).forEach((v, c) => (q[4 * i + c] = Number(v))));
  return q;
}

describe('fuse / eval / synth', () => {
  it('fuse on the trial and on its synthesised dump agree within 0.2° total RMSE (acceptance)', async () => {
    const trial = readTrial(TRIAL);
    const dump = join(dir, 't02.dump');
    expect(await runCli(['synth', TRIAL, '--out', dump], bufferIo())).toBe(EXIT_OK);
    const fromCsv = join(dir, 'csv.est.csv');
    const fromDump = join(dir, 'dump.est.csv');
    expect(await runCli(['fuse', TRIAL, '--out', fromCsv], bufferIo())).toBe(EXIT_OK);
    expect(await runCli(['fuse', dump, '--out', fromDump], bufferIo())).toBe(EXIT_OK);
    const a = readEstimates(fromCsv);
    const b = readEstimates(fromDump);
    expect(a.length).toBe(4 * trial.length);
    expect(b.length).toBe(4 * trial.length);
    const sa = scoreTrial(a, trial, { sixD: false });
    const sb = scoreTrial(b, trial, { sixD: false });
    expect(sa.total_deg).toBeLessThan(10);
    expect(Math.abs(sa.total_deg - sb.total_deg)).toBeLessThan(0.2);
  });

  it('eval prints JSON per trial with the mean, as the device sends it and from the CSV values, and scores prediction', async () => {
    const run = async (extra: string[]): Promise<{ feed: string; trials: Array<{ score: { total_deg: number }; prediction?: { removed_deg: number; predicted: { total_deg: number } } }>; mean: { total_deg: number } }> => {
      const io = bufferIo();
      expect(await runCli(['eval', TRIAL, '--json', ...extra], io)).toBe(EXIT_OK);
      return JSON.parse(io.stdout);
    };
    const device = await run(['--predict', '50']);
    const csv = await run(['--csv']);
    expect(device.feed).toBe('device');
    expect(csv.feed).toBe('csv');
    expect(device.trials).toHaveLength(1);
    expect(device.mean.total_deg).toBe(device.trials[0].score.total_deg);
    expect(device.mean.total_deg).not.toBe(csv.mean.total_deg);
    expect(Math.abs(csv.mean.total_deg - device.mean.total_deg)).toBeLessThan(0.2);
    const p = device.trials[0].prediction!;
    expect(Number.isFinite(p.predicted.total_deg)).toBe(true);
    expect(p.removed_deg).toBeGreaterThan(0);
    const table = bufferIo();
    expect(await runCli(['eval', TRIAL, '--filter', 'madgwick', '--no-mag'], table)).toBe(EXIT_OK);
    expect(table.stdout).toMatch(/madgwick \(6D\), as the device sends it\ntrial\s+total°\s+heading°\s+incl°\s+n\n02_undisturbed_slow_rotation_B\s+\d+\.\d{3}/);
    expect(table.stdout).toMatch(/\nmean\s+\d+\.\d{3}/);
  });

  it('eval --baseline prints each trial beside the baseline and flags the trials scored worse', async () => {
    // 20 s of trial 02's motion, so that five evals stay quick.
    const lines = gunzipSync(readFileSync(TRIAL)).toString('utf8').split('\n');
    const head = lines.findIndex((l) => l.startsWith('t,'));
    const short = join(dir, '02_undisturbed_slow_rotation_B.csv');
    writeFileSync(short, [...lines.slice(0, head + 1), ...lines.slice(head + 12_000, head + 17_700)].join('\n') + '\n');
    const ours = bufferIo();
    expect(await runCli(['eval', short, '--json'], ours)).toBe(EXIT_OK);
    const total = (JSON.parse(ours.stdout) as { trials: Array<{ score: { total_deg: number } }> }).trials[0].score.total_deg;
    const name = '02_undisturbed_slow_rotation_B';
    const file = join(dir, 'baseline.json');
    const write = (t: number): void => writeFileSync(file, JSON.stringify({ source: 'test', '9D': { [name]: { total: t, heading: 1, inclination: 0.5 } }, '6d': {} }));
    write(total - 0.5);
    const worse = bufferIo();
    expect(await runCli(['eval', short, '--baseline', file], worse)).toBe(EXIT_OK);
    expect(worse.stdout).toMatch(new RegExp(`${name}\\s+${total.toFixed(3)}.*\\s${(total - 0.5).toFixed(3)}\\s+1\\.000\\s+0\\.500\\s+\\+0\\.500\\s+WORSE`));
    expect(worse.stdout).toContain(`1 of 1 trials worse than the baseline (largest +0.500°): ${name}`);
    write(total + 0.25);
    const better = bufferIo();
    expect(await runCli(['eval', short, '--baseline', file, '--json'], better)).toBe(EXIT_OK);
    const j = JSON.parse(better.stdout) as { baseline: { source: string }; trials: Array<{ worse: boolean; delta_total_deg: number }> };
    expect(j.baseline.source).toBe('test');
    expect(j.trials[0].worse).toBe(false);
    expect(j.trials[0].delta_total_deg).toBeCloseTo(-0.25, 9);
    const sixD = bufferIo();
    expect(await runCli(['eval', short, '--no-mag', '--baseline', file], sixD)).toBe(EXIT_OK);
    expect(sixD.stdout).toContain('no trial worse than the baseline (1 not in the baseline)');
    writeFileSync(file, '{"9d": {"x": {"total": 1}}}');
    const bad = bufferIo();
    expect(await runCli(['eval', short, '--baseline', file], bad)).toBe(EXIT_RUNTIME);
    expect(bad.stderr).toMatch(/IMU_ERR_FILE.*needs finite total, heading and inclination/);
  });

  it('synth/eval --accel-fs: a fast translation clips at ±4 g; fuse and eval take a --clip-policy, pass (the default) scores better than withhold', async () => {
    // 35 s of trial 16 (fast translation) where its peaks pass 4 g.
    const lines = gunzipSync(readFileSync('data/broad/16_undisturbed_fast_translation_B.csv.gz')).toString('utf8').split('\n');
    const head = lines.findIndex((l) => l.startsWith('t,'));
    const short = join(dir, '16_undisturbed_fast_translation_B.csv');
    writeFileSync(short, [...lines.slice(0, head + 1), ...lines.slice(head + 9000, head + 19_000)].join('\n') + '\n');
    const dump = join(dir, 'trial16-4g.dump');
    expect(await runCli(['synth', short, '--out', dump, '--accel-fs', '4'], bufferIo())).toBe(EXIT_OK);
    const fused = bufferIo();
    expect(await runCli(['fuse', dump, '--out', join(dir, 'est16.csv')], fused)).toBe(EXIT_OK);
    expect(fused.stdout).toMatch(/clipped [1-9]\d*/);
    const scores: Record<string, number> = {};
    for (const policy of ['pass', 'withhold']) {
      const io = bufferIo();
      expect(await runCli(['eval', short, '--accel-fs', '4', '--clip-policy', policy, '--json'], io)).toBe(EXIT_OK);
      const j = JSON.parse(io.stdout) as { clipPolicy: string; ranges: object; trials: Array<{ score: { total_deg: number } }> };
      expect(j).toMatchObject({ clipPolicy: policy, ranges: { accelFsG: 4, gyroFsDps: 2000 } });
      scores[policy] = j.trials[0].score.total_deg;
    }
    expect(scores.pass).toBeLessThan(scores.withhold);
    const bad = bufferIo();
    expect(await runCli(['synth', short, '--out', dump, '--accel-fs', '3'], bad)).toBe(EXIT_USAGE);
    expect(bad.stderr).toContain("option '--accel-fs': expected one of 2, 4, 8, 16, got '3'");
    const badPolicy = bufferIo();
    expect(await runCli(['fuse', dump, '--out', join(dir, 'z.csv'), '--clip-policy', 'ignore'], badPolicy)).toBe(EXIT_USAGE);
    expect(badPolicy.stderr).toContain("option '--clip-policy': expected one of pass, withhold, got 'ignore'");
  }, 60_000);

  it('exit codes: usage errors 2, runtime errors 1 with the code', async () => {
    const io = bufferIo();
    expect(await runCli(['fuse', TRIAL, '--out', join(dir, 'x.csv'), '--filter', 'nope'], io)).toBe(EXIT_USAGE);
    expect(io.stderr).toContain("unknown filter 'nope'");
    expect(await runCli(['eval'], bufferIo())).toBe(EXIT_USAGE);
    expect(await runCli(['eval', TRIAL, '--predict', 'soon'], bufferIo())).toBe(EXIT_USAGE);
    const missing = bufferIo();
    expect(await runCli(['fuse', join(dir, 'missing.dump'), '--out', join(dir, 'y.csv')], missing)).toBe(EXIT_RUNTIME);
    expect(missing.stderr).toContain('IMU_ERR_FILE');
    const help = bufferIo();
    expect(await runCli(['eval', '--help'], help)).toBe(EXIT_OK);
    expect(help.stdout).toContain('--predict <ms>');
  });

  it('--offline warns that an explicit --filter is not used', async () => {
    const dump = 'test/fixtures/broad07-fast-rotation-10s.dump';
    const warning = /warning: --filter madgwick is ignored with --offline/;
    const fuse = bufferIo();
    expect(await runCli(['fuse', dump, '--out', join(dir, 'off.csv'), '--offline', '--filter', 'madgwick'], fuse)).toBe(EXIT_OK);
    expect(fuse.stderr).toMatch(warning);
    const quiet = bufferIo();
    expect(await runCli(['fuse', dump, '--out', join(dir, 'off2.csv'), '--offline'], quiet)).toBe(EXIT_OK);
    expect(quiet.stderr).not.toContain('warning');
    const evalIo = bufferIo();
    await runCli(['eval', join(dir, 'missing.csv'), '--offline', '--filter', 'madgwick'], evalIo);
    expect(evalIo.stderr).toMatch(warning);
    const plain = bufferIo();
    await runCli(['eval', join(dir, 'missing.csv'), '--filter', 'madgwick'], plain);
    expect(plain.stderr).not.toContain('warning');
  });
});

describe('calibrate mag', () => {
  it('fits the magnetometer of a dump and stores it for a serial number', async () => {
    const cfg = mkdtempSync(join(tmpdir(), 'imu-cfg-'));
    const io = bufferIo();
    expect(await runCli(['calibrate', 'mag', 'data/replay/broad-02-synth.dump', '--serial', 'SN42', '--config-dir', cfg], io)).toBe(EXIT_OK);
    expect(io.stdout).toMatch(/field \(µT\):\s+4\d\.\d\d/);
    const stored = JSON.parse(readFileSync(join(cfg, 'calibration.json'), 'utf8')) as { devices: Record<string, { magOffset: number[] }> };
    expect(stored.devices.SN42.magOffset).toHaveLength(3);
    expect(await runCli(['calibrate', 'mag', join(dir, 'none.dump')], bufferIo())).toBe(EXIT_RUNTIME);
  });
});
