import { describe, it, expect } from 'vitest';
import { applyCalibration, IDENTITY_CALIBRATION, validateCalibration, type DeviceCalibration } from '../../server/src/calibration/calibration.js';
import type { ImuSample } from '../../server/src/sample.js';

const CAL: DeviceCalibration = {
  gyroBias: [0.01, -0.02, 0.03],
  accOffset: [0.1, 0.2, -0.3],
  accScale: [1.01, 0.99, 1.02],
  magOffset: [10, -20, 5],
  magSoftIron: [[1.1, 0.1, 0], [0.1, 0.9, 0], [0, 0, 1]],
  updated: '2026-01-02T03:04:05.000Z',
};

function sample(mag: [number, number, number] | null): ImuSample {
  return { seq: 7, tUs: 1234, t: 0.5, dt: 0.004, gyr: [0.11, 0.18, 0.33], acc: [1.11, 0.2 + 0.99 * 2, -0.3 + 1.02 * 9.81], mag, flags: 3, clip: 0 };
}

describe('applyCalibration', () => {
  it('subtracts the gyro bias, removes acc offset/scale and applies hard + soft iron', () => {
    const out = applyCalibration(sample([20, -10, 45]), CAL);
    expect(out.seq).toBe(7);
    expect(out.tUs).toBe(1234);
    expect(out.flags).toBe(3);
    expect(out.gyr[0]).toBeCloseTo(0.1, 15);
    expect(out.gyr[1]).toBeCloseTo(0.2, 15);
    expect(out.gyr[2]).toBeCloseTo(0.3, 15);
    expect(out.acc[0]).toBeCloseTo(1, 14);
    expect(out.acc[1]).toBeCloseTo(2, 14);
    expect(out.acc[2]).toBeCloseTo(9.81, 14);
    // raw − offset = [10, 10, 40]
    expect(out.mag).toEqual([1.1 * 10 + 0.1 * 10, 0.1 * 10 + 0.9 * 10, 40]);
  });

  it('the identity calibration changes nothing; mag null stays null', () => {
    const s = sample([1, 2, 3]);
    expect(applyCalibration(s, IDENTITY_CALIBRATION)).toEqual(s);
    expect(applyCalibration(sample(null), CAL).mag).toBeNull();
  });

  it('reuses out storage (no allocation after the first use), also across mag null, and works in place', () => {
    const out = applyCalibration(sample([20, -10, 45]), CAL);
    const { gyr, acc, mag } = out;
    applyCalibration(sample(null), CAL, out);
    expect(out.mag).toBeNull();
    applyCalibration(sample([20, -10, 45]), CAL, out);
    expect(out.gyr).toBe(gyr);
    expect(out.acc).toBe(acc);
    expect(out.mag).toBe(mag);
    const s = sample([20, -10, 45]);
    applyCalibration(s, CAL, s);
    expect(s.mag).toEqual(out.mag);
    expect(s.acc).toEqual(out.acc);
  });
});

describe('validateCalibration', () => {
  it('accepts a calibration through JSON and returns a copy', () => {
    const back = validateCalibration(JSON.parse(JSON.stringify({ ...CAL, fitQuality: { magCoverage: 0.9 } })));
    expect(back).toEqual({ ...CAL, fitQuality: { magCoverage: 0.9 } });
  });

  it('names the bad field with IMU_ERR_CALIBRATION', () => {
    for (const [field, value] of [['gyroBias', [1, 2]], ['accScale', [1, 0, 1]], ['magSoftIron', [[1, 0, 0]]], ['updated', 'yesterday'], ['magOffset', [NaN, 0, 0]]] as const) {
      expect(() => validateCalibration({ ...CAL, [field]: value })).toThrowError(expect.objectContaining({ code: 'IMU_ERR_CALIBRATION', details: { field } }));
    }
    expect(() => validateCalibration(null)).toThrowError(expect.objectContaining({ code: 'IMU_ERR_CALIBRATION' }));
  });
});
