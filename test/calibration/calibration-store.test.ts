import { describe, it, expect, beforeEach, afterEach } from 'vitest';
import { mkdtempSync, readdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir, homedir } from 'node:os';
import { join } from 'node:path';
import { CalibrationStore, defaultConfigDir } from '../../server/src/calibration/calibration-store.js';
import { IDENTITY_CALIBRATION, type DeviceCalibration } from '../../server/src/calibration/calibration.js';

const CAL: DeviceCalibration = {
  ...IDENTITY_CALIBRATION,
  gyroBias: [0.01, -0.02, 0.03],
  magOffset: [10, -20, 5],
  updated: '2026-01-02T03:04:05.000Z',
};

let dir: string;
beforeEach(() => {
  dir = mkdtempSync(join(tmpdir(), 'imu-cal-'));
});
afterEach(() => {
  rmSync(dir, { recursive: true, force: true });
});

describe('defaultConfigDir', () => {
  it('prefers IMU_BRIDGE_CONFIG_DIR, then XDG_CONFIG_HOME, then ~/.config', () => {
    expect(defaultConfigDir({ IMU_BRIDGE_CONFIG_DIR: '/a', XDG_CONFIG_HOME: '/b' })).toBe('/a');
    expect(defaultConfigDir({ XDG_CONFIG_HOME: '/b' })).toBe(join('/b', 'imu-bridge'));
    expect(defaultConfigDir({})).toBe(join(homedir(), '.config', 'imu-bridge'));
    expect(new CalibrationStore({ env: { IMU_BRIDGE_CONFIG_DIR: dir } }).path).toBe(join(dir, 'calibration.json'));
  });
});

describe('CalibrationStore', () => {
  it('a missing file is empty, without error', () => {
    const store = new CalibrationStore({ dir: join(dir, 'not-yet') });
    expect(store.load()).toEqual({ devices: {} });
    expect(store.get('ABC')).toBeNull();
  });

  it('saves atomically (creating the directory, no temp file left) and loads back by serial', () => {
    const sub = join(dir, 'nested', 'imu-bridge');
    new CalibrationStore({ dir: sub }).save('TEENSY-123', CAL);
    expect(readdirSync(sub)).toEqual(['calibration.json']);
    const store = new CalibrationStore({ dir: sub });
    const res = store.load();
    expect(res.error).toBeUndefined();
    expect(res.devices['TEENSY-123']).toEqual(CAL);
    expect(store.get('TEENSY-123')).toEqual(CAL);
    // A second device keeps the first.
    store.save('OTHER', { ...CAL, gyroBias: [0, 0, 0] });
    const again = new CalibrationStore({ dir: sub }).load();
    expect(Object.keys(again.devices).sort()).toEqual(['OTHER', 'TEENSY-123']);
    expect(JSON.parse(readFileSync(join(sub, 'calibration.json'), 'utf8')).version).toBe(1);
  });

  it('reports a corrupt file instead of throwing', () => {
    writeFileSync(join(dir, 'calibration.json'), '{ not json');
    const res = new CalibrationStore({ dir }).load();
    expect(res.devices).toEqual({});
    expect(res.error?.code).toBe('IMU_ERR_CALIBRATION');
    writeFileSync(join(dir, 'calibration.json'), '[1, 2]');
    expect(new CalibrationStore({ dir }).load().error?.code).toBe('IMU_ERR_CALIBRATION');
  });

  it('skips an invalid entry, keeps the valid ones and names the bad one', () => {
    writeFileSync(join(dir, 'calibration.json'), JSON.stringify({ version: 1, devices: { GOOD: CAL, BAD: { ...CAL, accScale: [0, 1, 1] } } }));
    const res = new CalibrationStore({ dir }).load();
    expect(Object.keys(res.devices)).toEqual(['GOOD']);
    expect(res.error?.code).toBe('IMU_ERR_CALIBRATION');
    expect(res.error?.message).toContain('BAD');
  });

  it('save validates, and an unwritable directory is IMU_ERR_FILE', () => {
    const store = new CalibrationStore({ dir });
    expect(() => store.save('X', { ...CAL, magSoftIron: [[1]] })).toThrowError(expect.objectContaining({ code: 'IMU_ERR_CALIBRATION' }));
    expect(() => store.save('', CAL)).toThrowError(expect.objectContaining({ code: 'IMU_ERR_CALIBRATION' }));
    // A file where the directory should be.
    writeFileSync(join(dir, 'blocker'), 'x');
    expect(() => new CalibrationStore({ dir: join(dir, 'blocker') }).save('X', CAL)).toThrowError(expect.objectContaining({ code: 'IMU_ERR_FILE' }));
  });
});
