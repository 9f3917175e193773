import { describe, it, expect } from 'vitest';
import { PlotDecimator } from '../../server/src/pipeline/plot-decimator.js';
import { quatFromEulerZYX } from '../../server/src/math/quat.js';
import type { ImuSample } from '../../server/src/sample.js';

const sample = (i: number, rate = 1000, mag = i % 10 === 0): ImuSample => ({
  seq: i, tUs: i * 1000, t: i / rate, dt: 1 / rate, gyr: [i, 0, 0], acc: [0, 0, 9.8], mag: mag ? [i, 2, 3] : null, flags: 0,
});

describe('PlotDecimator', () => {
  it('keeps at most 100 points per second of device time and returns each batch once', () => {
    const d = new PlotDecimator();
    const q = quatFromEulerZYX(0.5, 0.2, -0.1);
    for (let i = 0; i < 1000; i++) d.add(sample(i), q);
    const b = d.take();
    expect(b).not.toBeNull();
    expect(b!.t.length).toBe(100);
    expect(b!.gyr[0][1]).toBe(10);
    expect(b!.eulerDeg[0][0]).toBeCloseTo(0.5 * 180 / Math.PI, 9);
    expect(b!.eulerDeg[2][0]).toBeCloseTo(-0.1 * 180 / Math.PI, 9);
    expect(b!.mag[0][3]).toBe(30);
    expect(d.take()).toBeNull();
  });

  it('keeps every sample of a slow stream and sends null before the first mag', () => {
    const d = new PlotDecimator();
    for (let i = 0; i < 5; i++) d.add(sample(i, 50, i >= 2), [1, 0, 0, 0]);
    const b = d.take()!;
    expect(b.t.length).toBe(5);
    expect(b.mag[0].slice(0, 3)).toEqual([null, null, 2]);
    expect(JSON.parse(JSON.stringify(b)).mag[0][0]).toBeNull();
  });

  it('restarts when the device clock goes backwards', () => {
    const d = new PlotDecimator();
    for (let i = 0; i < 50; i++) d.add(sample(i), [1, 0, 0, 0]);
    for (let i = 0; i < 50; i++) d.add(sample(i), [1, 0, 0, 0]);
    expect(d.take()!.t.length).toBe(10);
  });
});
