import { describe, it, expect } from 'vitest';
import { mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { CalibrationStage } from '../../server/src/pipeline/calibration-stage.js';
import { CalibrationStore } from '../../server/src/calibration/calibration-store.js';
import type { ImuSample } from '../../server/src/sample.js';

const BIAS: [number, number, number] = [0.02, -0.01, 0.005];
let seq = 0;
function sample(moving = false, mag: [number, number, number] | null = null): ImuSample {
  const i = seq++;
  const wobble = moving ? Math.sin(i / 5) : 0;
  return { seq: i, tUs: i * 1000, t: i / 1000, dt: 0.001, gyr: [BIAS[0] + wobble, BIAS[1], BIAS[2]], acc: [0, wobble * 3, 9.81], mag, flags: 0 };
}

describe('CalibrationStage', () => {
  it('measures the start-up bias when still, removes it and stores it per serial', () => {
    const store = new CalibrationStore({ dir: mkdtempSync(join(tmpdir(), 'imu-cal-')) });
    const logs: string[] = [];
    const c = new CalibrationStage(store, (_l, m) => logs.push(m));
    c.setDevice('SN1');
    expect(c.status().updated).toBeNull(); // nothing stored yet
    let out = c.apply(sample());
    expect(out.gyr[0]).toBeCloseTo(BIAS[0], 9);
    for (let i = 0; i < 1200; i++) out = c.apply(sample());
    expect(c.status().startupBias).toBe('off');
    expect(out.gyr[0]).toBeCloseTo(0, 6);
    expect(store.get('SN1')?.gyroBias[0]).toBeCloseTo(BIAS[0], 6);
    expect(c.status().updated).toBe(store.get('SN1')?.updated);
    expect(Date.parse(c.status().updated!)).toBeGreaterThan(Date.parse('2020-01-01'));
    // A new stage for the same device loads it.
    const again = new CalibrationStage(store, () => undefined, false);
    store.load();
    again.setDevice('SN1');
    expect(again.apply(sample()).gyr[1]).toBeCloseTo(0, 6);
  });

  it('estimate_bias resolves when still and rejects with IMU_ERR_CALIBRATION on motion', async () => {
    const c = new CalibrationStage(null, () => undefined, false);
    const p = c.estimateBias(0.5);
    for (let i = 0; i < 600; i++) c.apply(sample());
    const bias = await p;
    expect(bias[2]).toBeCloseTo(BIAS[2], 6);
    const q = c.estimateBias(0.5);
    for (let i = 0; i < 600; i++) c.apply(sample(true));
    await expect(q).rejects.toMatchObject({ code: 'IMU_ERR_CALIBRATION' });
  });

  it('fits the magnetometer from collected points and refuses a stop without start', () => {
    const c = new CalibrationStage(null, () => undefined, false);
    expect(() => c.magCalStop()).toThrow(expect.objectContaining({ code: 'IMU_ERR_CALIBRATION' }));
    expect(c.status().magCalCoverage).toBeNull();
    c.magCalStart();
    expect(c.status()).toMatchObject({ magCalPoints: 0, magCalCoverage: 0 });
    const off: [number, number, number] = [10, -5, 3];
    const seen: number[] = [];
    for (let i = 0; i < 2000; i++) {
      if (i % 100 === 0) seen.push(c.status().magCalCoverage!);
      const u = (i * 0.618034) % 1, v = (i * 0.41421) % 1;
      const th = 2 * Math.PI * u, ph = Math.acos(2 * v - 1);
      c.apply(sample(false, [off[0] + 45 * Math.sin(ph) * Math.cos(th), off[1] + 45 * Math.sin(ph) * Math.sin(th), off[2] + 45 * Math.cos(ph)]));
    }
    expect(c.status().magCalPoints).toBe(2000);
    const live = c.status().magCalCoverage!;
    // Coverage grows while collecting and ends where the fit's own measure ends.
    for (let i = 1; i < seen.length; i++) expect(seen[i]).toBeGreaterThanOrEqual(seen[i - 1] - 0.02);
    expect(seen[0]).toBe(0);
    const r = c.magCalStop();
    expect(live).toBe(r.coverage);
    expect(live).toBeGreaterThan(0.9);
    expect(c.status().magCalCoverage).toBeNull();
    expect(r.offset[0]).toBeCloseTo(10, 3);
    expect(r.fieldStrength).toBeCloseTo(45, 2);
    expect(r.stored).toBe(false);
    const out = c.apply(sample(false, [off[0] + 45, off[1], off[2]]));
    expect(out.mag![0]).toBeCloseTo(45, 3);
  });

  it('reports low live coverage while the points reach only one side', () => {
    const c = new CalibrationStage(null, () => undefined, false);
    c.magCalStart();
    // A small cap around +x: too little of the sphere for a fit, coverage small but known.
    for (let i = 0; i < 400; i++) {
      const a = (i * 0.618034) % 1, b = (i * 0.41421) % 1;
      c.apply(sample(false, [45, 12 * (a - 0.5), 12 * (b - 0.5)]));
    }
    const cov = c.status().magCalCoverage!;
    expect(cov).toBeGreaterThanOrEqual(0);
    expect(cov).toBeLessThan(0.15);
  });
});
