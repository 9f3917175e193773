import { describe, it, expect } from 'vitest';
import { existsSync, mkdtempSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { runCli, EXIT_OK, EXIT_RUNTIME, EXIT_USAGE } from '../../server/src/cli/main.js';
import { bufferIo } from './helpers.js';

/** 30 s of the bundled demo: the head turned through nearly every direction (gaps 14 %). */
const TURNING = 'data/replay/broad-02-synth.dump';
/** 10 s of tapping on a board that otherwise lies still: its noise fits a 1.5 µT "field". */
const RESTING = 'test/fixtures/broad25-tapping-10s.dump';

const storedFile = (cfg: string): { devices: Record<string, { magOffset: number[]; updated: string }>; history?: Record<string, unknown[]> } =>
  JSON.parse(readFileSync(join(cfg, 'calibration.json'), 'utf8'));

describe('calibrate mag / show / restore / clear', () => {
  it('refuses a resting board with IMU_ERR_CAL_REFUSED naming gaps and field, and stores nothing', async () => {
    const cfg = mkdtempSync(join(tmpdir(), 'imu-cfg-'));
    const io = bufferIo();
    expect(await runCli(['calibrate', 'mag', RESTING, '--serial', 'SN1', '--config-dir', cfg], io)).toBe(EXIT_RUNTIME);
    expect(io.stdout).toMatch(/gaps:\s+9\d\.\d %/);
    expect(io.stderr).toMatch(/^error IMU_ERR_CAL_REFUSED: magnetometer fit refused: gaps 9\d\.\d % \(need < 15 %\).*field 1\.\d µT \(need 22–67 µT\); nothing stored/);
    expect(existsSync(join(cfg, 'calibration.json'))).toBe(false);
  });

  it('keeps a plausible fit for a serial, restores the uncalibrated state before it, clears, and restores the clear', async () => {
    const cfg = mkdtempSync(join(tmpdir(), 'imu-cfg-'));
    const run = async (...args: string[]): Promise<{ code: number; out: string; err: string }> => {
      const io = bufferIo();
      const code = await runCli([...args, '--config-dir', cfg], io);
      return { code, out: io.stdout, err: io.stderr };
    };
    const fit = await run('calibrate', 'mag', TURNING, '--serial', 'SN2');
    expect(fit.code).toBe(EXIT_OK);
    expect(fit.out).toMatch(/gaps:\s+1\d\.\d %/);
    expect(fit.out).toContain('stored for device SN2');
    const first = storedFile(cfg).devices.SN2;
    expect(first.magOffset).toHaveLength(3);
    expect((await run('calibrate', 'show', '--serial', 'SN2')).out).toMatch(/in use: +\S+: mag field 4\d\.\d µT.*gaps 1\d\.\d %[\s\S]*earlier 1: none \(uncalibrated\)/);
    // Restore goes back to before the first calibration: none.
    const back = await run('calibrate', 'restore', '--serial', 'SN2');
    expect(back.code).toBe(EXIT_OK);
    expect(back.out).toContain('no calibration');
    expect(storedFile(cfg).devices.SN2).toBeUndefined();
    const empty = await run('calibrate', 'restore', '--serial', 'SN2');
    expect(empty.code).toBe(EXIT_RUNTIME);
    expect(empty.err).toMatch(/IMU_ERR_CALIBRATION: device SN2 has no earlier calibration/);
    // Keep again, clear, restore the clear.
    expect((await run('calibrate', 'mag', TURNING, '--serial', 'SN2')).code).toBe(EXIT_OK);
    const kept = storedFile(cfg).devices.SN2;
    const cleared = await run('calibrate', 'clear', '--serial', 'SN2');
    expect(cleared.out).toContain('cleared device SN2');
    expect(storedFile(cfg).devices.SN2).toBeUndefined();
    expect((await run('calibrate', 'clear', '--serial', 'SN2')).out).toContain('has no stored calibration');
    expect((await run('calibrate', 'restore', '--serial', 'SN2')).code).toBe(EXIT_OK);
    expect(storedFile(cfg).devices.SN2).toEqual(kept);
    expect((await run('calibrate', 'restore')).code).toBe(EXIT_USAGE);
  });
});
