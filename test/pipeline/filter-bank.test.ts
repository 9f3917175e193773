import { describe, it, expect } from 'vitest';
import { FilterBank } from '../../server/src/pipeline/filter-bank.js';
import type { ImuSample } from '../../server/src/sample.js';

const still = (i: number): ImuSample => ({ seq: i, tUs: i * 1000, t: i / 1000, dt: 0.001, gyr: [0, 0, 0.5], acc: [0, 0, 9.81], mag: [20, 0, -40], flags: 0 });

describe('FilterBank', () => {
  it('runs the main and comparison filters on each sample', () => {
    const b = new FilterBank({ filter: 'vqf' });
    b.setCompare(['madgwick', 'gyro']);
    for (let i = 0; i < 1000; i++) b.update(still(i));
    expect(b.mainName).toBe('vqf');
    expect(Object.keys(b.compareQuats())).toEqual(['madgwick', 'gyro']);
    const q = b.quat();
    expect(Math.hypot(...q)).toBeCloseTo(1, 9);
    expect(b.rateOf()[2]).toBeCloseTo(0.5, 1);
    expect(Number.isFinite(b.flatAngles().compDeg)).toBe(true);
  });

  it('switches filters with fresh state and remembered params; refuses unknown names and bad params', () => {
    const b = new FilterBank({ filter: 'madgwick' });
    b.setParams({ beta: 0.2 });
    b.setMain('vqf');
    expect(b.mainName).toBe('vqf');
    b.setMain('madgwick');
    expect(b.mainParams()).toMatchObject({ beta: 0.2 });
    expect(() => b.setMain('nope')).toThrow(expect.objectContaining({ code: 'IMU_ERR_UNKNOWN_FILTER' }));
    expect(() => b.setParams({ nope: 1 })).toThrow(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION' }));
    expect(() => b.setParams({ beta: 1 }, 'mahony')).toThrow(expect.objectContaining({ code: 'IMU_ERR_UNKNOWN_FILTER' }));
    expect(() => b.setCompare(['vqf', 'nope'])).toThrow(expect.objectContaining({ code: 'IMU_ERR_UNKNOWN_FILTER' }));
    expect(b.compareNames).toEqual([]);
  });

  it('ignores the magnetometer with useMag false', () => {
    const withMag = new FilterBank({ filter: 'vqf' });
    const noMag = new FilterBank({ filter: 'vqf', useMag: false });
    for (let i = 0; i < 3000; i++) {
      withMag.update(still(i));
      noMag.update(still(i));
    }
    expect(withMag.quat()).not.toEqual(noMag.quat());
  });
});
