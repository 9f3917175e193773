import { describe, it, expect } from 'vitest';
import { spawnSync } from 'node:child_process';
import { mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { evaluateTrials } from '../../server/src/cli/trial-evaluation.js';

const ROOT = join(import.meta.dirname, '..', '..');
const TRIALS = ['02_undisturbed_slow_rotation_B', '33_disturbed_attached_magnet_2cm', '16_undisturbed_fast_translation_B'].map((t) => `data/broad/${t}.csv.gz`);

const evalJson = (args: string[]): { trials: Array<{ trial: string; score: object }>; mean: object } => {
  const r = spawnSync(process.execPath, ['bin/imu-bridge.js', 'eval', '--json', ...args], { cwd: ROOT, encoding: 'utf8' });
  expect(r.stderr).toBe('');
  expect(r.status).toBe(0);
  return JSON.parse(r.stdout) as { trials: Array<{ trial: string; score: object }>; mean: object };
};

describe('eval on worker threads (the built CLI)', () => {
  let inThread9D: ReturnType<typeof evaluateTrials> | undefined;
  const inThread = (): ReturnType<typeof evaluateTrials> => (inThread9D ??= evaluateTrials(TRIALS.map((t) => join(ROOT, t)), { filter: 'vqf', useMag: true }));

  // 2 threads: one reader and this thread scoring; 4: two readers and two scorers (one a worker).
  it.each([2, 4])('gives the in-thread scores, in the order of the paths, on %i threads', (jobs) => {
    const parallel = evalJson(['--jobs', String(jobs), ...TRIALS]);
    expect(parallel.trials.map((t) => t.trial)).toEqual(inThread().trials.map((t) => t.trial));
    expect(parallel.trials.map((t) => t.score)).toEqual(inThread().trials.map((t) => t.score));
    expect(parallel.mean).toEqual(inThread().mean);
  });

  it('gives the in-thread scores for the CSV feed and 6D too', () => {
    const parallel = evalJson(['--jobs', '3', '--csv', '--no-mag', ...TRIALS]);
    const inThread = evaluateTrials(TRIALS.map((t) => join(ROOT, t)), { filter: 'vqf', useMag: false, feed: 'csv' });
    expect(parallel.trials.map((t) => t.score)).toEqual(inThread.trials.map((t) => t.score));
  });

  it('fails with the error the reader met, naming the trial, when a trial cannot be read', () => {
    // A trial's header with a row that is no number: it passes the check at the door, the reader refuses it.
    const bad = join(mkdtempSync(join(tmpdir(), 'imu-pool-')), 'bad.csv');
    writeFileSync(bad, 't,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z,quat_w,quat_x,quat_y,quat_z,movement\n0,x,0,0,0,0,9.8,20,0,-40,1,0,0,0,1\n');
    const r = spawnSync(process.execPath, ['bin/imu-bridge.js', 'eval', '--jobs', '2', TRIALS[0], bad, TRIALS[1]], { cwd: ROOT, encoding: 'utf8' });
    expect(r.status).not.toBe(0);
    expect(r.stderr).toMatch(/bad\.csv/);
    expect(r.stderr).toMatch(/IMU_ERR_BAD_TRIAL/);
  });

  it('refuses a file that is not a trial before any worker starts, naming it', () => {
    const r = spawnSync(process.execPath, ['bin/imu-bridge.js', 'eval', '--jobs', '2', TRIALS[0], 'README.md'], { cwd: ROOT, encoding: 'utf8' });
    expect(r.status).not.toBe(0);
    expect(r.stderr).toMatch(/README\.md/);
  });

  it('refuses --jobs that is not a positive whole number', () => {
    const r = spawnSync(process.execPath, ['bin/imu-bridge.js', 'eval', '--jobs', '1.5', TRIALS[0]], { cwd: ROOT, encoding: 'utf8' });
    expect(r.status).toBe(2);
    expect(r.stderr).toMatch(/--jobs/);
  });
});
