/** Input files are told by their first bytes, and every command that reads one refuses the wrong kind with IMU_ERR_FILE naming what it is and what fits. */
import { copyFileSync, existsSync, mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { gunzipSync } from 'node:zlib';
import { describe, expect, it } from 'vitest';
import { EXIT_RUNTIME, runCli } from '../../server/src/cli/main.js';
import { classifyInput, checkInputFile, SNIFF_BYTES } from '../../server/src/cli/input-file-check.js';
import { bufferIo } from './helpers.js';

const TRIAL_GZ = 'data/broad/02_undisturbed_slow_rotation_B.csv.gz';
const DUMP = 'test/fixtures/broad07-fast-rotation-10s.dump';
const COURSE_LINES = 'QC 0.7071 0.7071 0 0\nEA 1.5 20.0 -3.25\nQC 0.7071 0.7071 0.001 0\nEA 1.5 20.1 -3.25\n'.repeat(20);

describe('classifyInput', () => {
  it('tells a device dump, a course text recording, trial CSVs (gzip or plain, cut short) and fuse output apart', () => {
    expect(classifyInput(readFileSync(DUMP))).toBe('dump');
    expect(classifyInput(Buffer.from(COURSE_LINES))).toBe('course-text');
    const gz = readFileSync(TRIAL_GZ);
    expect(classifyInput(gz.subarray(0, SNIFF_BYTES))).toBe('trial-csv');
    expect(classifyInput(gunzipSync(gz).subarray(0, 5000))).toBe('trial-csv');
    expect(classifyInput(Buffer.from('t,w,x,y,z\n0.000000,1,0,0,0\n'))).toBe('estimates-csv');
  });

  it('calls other text text and other bytes binary', () => {
    expect(classifyInput(readFileSync('README.md').subarray(0, SNIFF_BYTES))).toBe('text');
    expect(classifyInput(Buffer.from('a,b,c\n1,2,3\n'))).toBe('text');
    const noise = Buffer.alloc(4096);
    for (let i = 0; i < noise.length; i++) noise[i] = (i * 7919 + 13) & 0xff;
    expect(classifyInput(noise)).toBe('binary');
    expect(classifyInput(Buffer.from([0x1f, 0x8b, 1, 2, 3]))).toBe('binary');
  });

  it('checkInputFile names the kind and the commands that fit it', () => {
    let err: (Error & { code?: string; details?: unknown }) | undefined;
    try {
      checkInputFile(TRIAL_GZ, 'serve --replay', ['dump', 'course-text'], 'replay file');
    } catch (e) {
      err = e as Error;
    }
    expect(err?.code).toBe('IMU_ERR_FILE');
    expect(err?.message).toMatch(/is a dataset trial CSV, not what `serve --replay` needs .*`synth`/);
    expect(checkInputFile(DUMP, 'fuse', ['dump', 'trial-csv'])).toBe('dump');
  });
});

describe('the CLI checks every input at the door', () => {
  const dir = mkdtempSync(join(tmpdir(), 'imu-input-door-'));
  const text = join(dir, 'notes.txt');
  writeFileSync(text, 'just some notes\nnothing to see here\n');
  const estimates = join(dir, 'est.csv');
  writeFileSync(estimates, 't,w,x,y,z\n0.000000,1.000000000,0.000000000,0.000000000,0.000000000\n');

  for (const [argv, what] of [
    [['serve', '--replay', 'README.md', '--http-port', '0'], /replay file 'README.md' is a text file .*`serve --replay` needs/],
    [['serve', '--replay', TRIAL_GZ, '--http-port', '0'], /is a dataset trial CSV.*`synth` to make a dump/],
    [['fuse', text, '--out', join(dir, 'out1.csv')], /input '.*notes.txt' is a text file.*`fuse` needs \(a device recording \(dump\) or a dataset trial CSV\)/],
    [['fuse', estimates, '--out', join(dir, 'out2.csv')], /is an orientation CSV written by `fuse`/],
    [['eval', DUMP], /trial '.*' is a device recording \(dump\), not what `eval` needs.*fits `serve --replay`, `fuse`, `calibrate`/],
    [['synth', DUMP, '--out', join(dir, 'out3.dump')], /not what `synth` needs/],
    [['calibrate', 'mag', TRIAL_GZ], /dump '.*' is a dataset trial CSV, not what `calibrate mag` needs/],
    [['calibrate', 'accel', text], /not what `calibrate accel` needs/],
    [['fuse', dir, '--out', join(dir, 'out4.csv')], /is a folder/],
  ] as const) {
    it(`${argv.slice(0, 2).join(' ')} ${argv[0] === 'serve' ? argv[2] : ''}: refused with IMU_ERR_FILE, nothing written`, async () => {
      const io = bufferIo();
      expect(await runCli([...argv], io)).toBe(EXIT_RUNTIME);
      expect(io.stderr).toMatch(/IMU_ERR_FILE/);
      expect(io.stderr).toMatch(what);
      expect(io.stdout).not.toContain('open http');
      for (const out of ['out1.csv', 'out2.csv', 'out3.dump', 'out4.csv']) expect(existsSync(join(dir, out))).toBe(false);
    });
  }

  it('fuse reads a trial by its content, whatever its name', async () => {
    const renamed = join(dir, 'trial.data');
    copyFileSync(TRIAL_GZ, renamed);
    const io = bufferIo();
    expect(await runCli(['fuse', renamed, '--out', join(dir, 'est-renamed.csv')], io)).toBe(0);
    expect(readFileSync(join(dir, 'est-renamed.csv'), 'utf8').split('\n')[0]).toBe('t,w,x,y,z');
  });

  it('serve --record-dir that cannot be made (under /proc) fails at once with IMU_ERR_FILE', async () => {
    const io = bufferIo();
    const dump = 'data/replay/broad-02-synth.dump';
    expect(await runCli(['serve', '--replay', dump, '--http-port', '0', '--record-dir', '/proc/imu-bridge-test/rec'], io)).toBe(EXIT_RUNTIME);
    expect(io.stderr).toMatch(/IMU_ERR_FILE.*option '--record-dir': cannot make folder '\/proc\/imu-bridge-test\/rec'/);
    expect(io.stdout).not.toContain('open http');
  });
});
