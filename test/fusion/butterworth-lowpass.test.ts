import { describe, it, expect } from 'vitest';
import { ButterworthLowpass } from '../../server/src/fusion/butterworth-lowpass.js';

describe('ButterworthLowpass', () => {
  it('outputs a constant input unchanged from the first sample (mean-initialised start)', () => {
    const f = new ButterworthLowpass(2, 1, 0.01);
    const out = [0, 0];
    for (let i = 0; i < 500; i++) {
      f.step([3, -2], out);
      expect(out[0]).toBeCloseTo(3, 10);
      expect(out[1]).toBeCloseTo(-2, 10);
    }
  });

  it('averages the start-up samples, then follows a step with unit DC gain', () => {
    const f = new ButterworthLowpass(1, 0.5, 0.01);
    const out = [0];
    f.step([1], out);
    f.step([3], out);
    expect(out[0]).toBe(2);
    for (let i = 0; i < 2000; i++) f.step([10], out);
    expect(out[0]).toBeCloseTo(10, 6);
  });

  it('passes slow and attenuates fast sines (cut-off √2/(2πτ))', () => {
    const amp = (freq: number): number => {
      const f = new ButterworthLowpass(1, 1, 0.01);
      const out = [0];
      let peak = 0;
      for (let i = 0; i < 20000; i++) {
        f.step([Math.sin(2 * Math.PI * freq * i * 0.01)], out);
        if (i > 10000) peak = Math.max(peak, Math.abs(out[0]));
      }
      return peak;
    };
    expect(amp(0.02)).toBeGreaterThan(0.99);
    expect(amp(2.25)).toBeLessThan(0.01); // ≈ 10 × fc: −40 dB for a 2nd-order filter
  });

  it('tau 0 passes through; state round-trips', () => {
    const p = new ButterworthLowpass(1, 0, 0.01);
    const out = [0];
    p.step([7], out);
    expect(out[0]).toBe(7);
    const a = new ButterworthLowpass(1, 0.2, 0.01);
    for (let i = 0; i < 100; i++) a.step([Math.sin(i)], out);
    const b = new ButterworthLowpass(1, 0.2, 0.01);
    b.setState(JSON.parse(JSON.stringify(a.getState())));
    const o2 = [0];
    for (let i = 0; i < 10; i++) { a.step([i], out); b.step([i], o2); expect(o2[0]).toBe(out[0]); }
    expect(() => b.setState({ ...a.getState(), z: [1] })).toThrow(/option 'state'/);
  });
});
