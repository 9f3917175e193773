import { describe, it, expect, beforeEach, afterEach } from 'vitest';
import { mkdtempSync, readdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir, homedir } from 'node:os';
import { join } from 'node:path';
import { CalibrationStore, defaultConfigDir, MAX_HISTORY } from '../../server/src/calibration/calibration-store.js';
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
    expect(store.load()).toEqual({ devices: new Map() });
    expect(store.get('ABC')).toBeNull();
  });

  it('saves atomically (creating the directory, no temp file left) and loads back by serial', () => {
    const sub = join(dir, 'nested', 'imu-bridge');
    new CalibrationStore({ dir: sub }).save('TEENSY-123', CAL);
    expect(readdirSync(sub)).toEqual(['calibration.json']);
    const store = new CalibrationStore({ dir: sub });
    const res = store.load();
    expect(res.error).toBeUndefined();
    expect(res.devices.get('TEENSY-123')).toEqual(CAL);
    expect(store.get('TEENSY-123')).toEqual(CAL);
    // A second device keeps the first.
    store.save('OTHER', { ...CAL, gyroBias: [0, 0, 0] });
    const again = new CalibrationStore({ dir: sub }).load();
    expect([...again.devices.keys()].sort()).toEqual(['OTHER', 'TEENSY-123']);
    expect(JSON.parse(readFileSync(join(sub, 'calibration.json'), 'utf8')).version).toBe(1);
  });

  it('reports a corrupt file instead of throwing', () => {
    writeFileSync(join(dir, 'calibration.json'), '{ not json');
    const res = new CalibrationStore({ dir }).load();
    expect(res.devices.size).toBe(0);
    expect(res.error?.code).toBe('IMU_ERR_CALIBRATION');
    writeFileSync(join(dir, 'calibration.json'), '[1, 2]');
    expect(new CalibrationStore({ dir }).load().error?.code).toBe('IMU_ERR_CALIBRATION');
  });

  it('skips an invalid entry, keeps the valid ones and names the bad one', () => {
    writeFileSync(join(dir, 'calibration.json'), JSON.stringify({ version: 1, devices: { GOOD: CAL, BAD: { ...CAL, accScale: [0, 1, 1] } } }));
    const res = new CalibrationStore({ dir }).load();
    expect([...res.devices.keys()]).toEqual(['GOOD']);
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

  // Serial numbers come from the device's USB descriptor and the file from the user: either may be
  // the name of an Object.prototype member, which must be data like any other serial.
  it.each(['__proto__', 'constructor', 'toString', 'hasOwnProperty', 'valueOf'])('a serial number %s is an ordinary key', (serial) => {
    const store = new CalibrationStore({ dir });
    store.load();
    expect(store.get(serial)).toBeNull();
    expect(store.get('GOOD')).toBeNull();
    store.save('GOOD', CAL);
    store.save(serial, { ...CAL, gyroBias: [0.5, 0.25, -0.125] });
    const raw = JSON.parse(readFileSync(join(dir, 'calibration.json'), 'utf8')) as { devices: object };
    expect(Object.keys(raw.devices).sort()).toEqual(['GOOD', serial].sort());
    const again = new CalibrationStore({ dir });
    const res = again.load();
    expect(res.error).toBeUndefined();
    expect([...res.devices.keys()].sort()).toEqual(['GOOD', serial].sort());
    expect(again.get(serial)?.gyroBias).toEqual([0.5, 0.25, -0.125]);
    expect(again.get('GOOD')).toEqual(CAL);
    // Nothing leaked onto Object.prototype or the store's own lookups.
    expect(({} as Record<string, unknown>).gyroBias).toBeUndefined();
    expect(again.get('gyroBias')).toBeNull();
  });

  it('a file whose device entries are named like Object.prototype members loads them as entries', () => {
    const text = `{"version":1,"devices":{"__proto__":${JSON.stringify({ ...CAL, gyroBias: [1, 2, 3] })},"constructor":{"gyroBias":"bad"},"toString":${JSON.stringify(CAL)}}}`;
    writeFileSync(join(dir, 'calibration.json'), text);
    const store = new CalibrationStore({ dir });
    const res = store.load();
    expect([...res.devices.keys()].sort()).toEqual(['__proto__', 'toString']);
    expect(res.error?.code).toBe('IMU_ERR_CALIBRATION');
    expect(res.error?.details?.skipped).toEqual(['constructor']);
    expect(store.get('__proto__')?.gyroBias).toEqual([1, 2, 3]);
    expect(store.get('constructor')).toBeNull();
    expect(store.get('hasOwnProperty')).toBeNull();
    expect(store.get('magOffset')).toBeNull();
  });

  it('keeps earlier calibrations (at most MAX_HISTORY) across a reload; restorePrevious and clear undo each other', () => {
    const store = new CalibrationStore({ dir });
    const nth = (i: number): DeviceCalibration => ({ ...CAL, magOffset: [i, 0, 0], updated: new Date(Date.UTC(2026, 0, 1, 0, i)).toISOString() });
    store.save('SN', nth(0), { keepPrevious: true });
    expect(store.previous('SN').map((c) => c.updated)).toEqual([IDENTITY_CALIBRATION.updated]);
    store.save('SN', nth(1)); // e.g. a start-up bias: no history entry
    expect(store.previous('SN')).toHaveLength(1);
    for (let i = 2; i < 2 + MAX_HISTORY + 3; i++) store.save('SN', nth(i), { keepPrevious: true });
    const reloaded = new CalibrationStore({ dir });
    expect(reloaded.load().error).toBeUndefined();
    expect(reloaded.previous('SN')).toHaveLength(MAX_HISTORY);
    expect(reloaded.previous('SN')[0].magOffset[0]).toBe(MAX_HISTORY + 3);
    expect(reloaded.restorePrevious('SN')!.magOffset[0]).toBe(MAX_HISTORY + 3);
    expect(reloaded.get('SN')!.magOffset[0]).toBe(MAX_HISTORY + 3);
    expect(reloaded.clear('SN')).toBe(true);
    expect(reloaded.get('SN')).toBeNull();
    expect(reloaded.clear('SN')).toBe(false);
    expect(reloaded.restorePrevious('SN')!.magOffset[0]).toBe(MAX_HISTORY + 3);
    // A serial that names an Object.prototype member is a device like any other.
    expect(() => reloaded.restorePrevious('__proto__')).toThrowError(expect.objectContaining({ code: 'IMU_ERR_CALIBRATION' }));
    expect(reloaded.clear('constructor')).toBe(false);
  });
});
