/** Link checks with known answers: a clean link, a lossy one, I2C errors, corrupt frames, a reset, no samples. */
import { describe, expect, it } from 'vitest';
import { linkChecks, type LinkMeasurement } from '../../server/src/doctor/link-checks.js';

const clean: LinkMeasurement = {
  hostSeconds: 5,
  deviceSeconds: 4.999,
  samples: 5000,
  nominalRateHz: 1000,
  lost: 0,
  overrunFlags: 0,
  deviceOverruns: 0,
  i2cErrorSamples: 0,
  deviceI2cErrors: 0,
  crcErrors: 0,
  badFrames: 0,
  duplicates: 0,
  resets: 0,
};
const byId = (m: LinkMeasurement) => new Map(linkChecks(m).map((c) => [c.id, c]));

describe('linkChecks', () => {
  it('passes a clean link at the nominal rate, with the figures', () => {
    const c = byId(clean);
    expect([...c.values()].map((x) => x.status)).toEqual(['pass', 'pass', 'pass', 'pass']);
    expect(c.get('rate')!.figure).toMatch(/^1000\.0 Hz delivered of 1000 Hz/);
    expect(c.get('rate')!.value as number).toBeCloseTo(1000, 0);
  });

  it('fails a lossy link: 5 % lost by seq gaps, rate down', () => {
    const c = byId({ ...clean, samples: 4750, lost: 250, overrunFlags: 20, deviceOverruns: 250 });
    expect(c.get('loss')!.status).toBe('fail');
    expect(c.get('loss')!.figure).toBe('250 of 5000 (5.0 %) by seq gaps, 20 OVERRUN flags, device overruns +250');
    expect(c.get('loss')!.advice).toContain('OVERRUN');
    expect(c.get('rate')!.status).toBe('warn');
  });

  it('warns a small loss and an I2C error or two, fails many I2C errors', () => {
    const c = byId({ ...clean, samples: 4990, lost: 10, i2cErrorSamples: 2, deviceI2cErrors: 2 });
    expect(c.get('loss')!.status).toBe('warn');
    expect(c.get('i2c')!.status).toBe('warn');
    expect(byId({ ...clean, i2cErrorSamples: 400 }).get('i2c')!.status).toBe('fail');
    expect(byId({ ...clean, i2cErrorSamples: 400 }).get('i2c')!.advice).toContain('pull-ups');
  });

  it('warns CRC errors and duplicates, fails a device reset', () => {
    const c = byId({ ...clean, crcErrors: 3, duplicates: 5 });
    expect(c.get('integrity')!.status).toBe('warn');
    expect(c.get('integrity')!.figure).toBe('3 CRC errors, 0 malformed, 5 duplicates, 0 device resets');
    const r = byId({ ...clean, resets: 1 }).get('integrity')!;
    expect(r.status).toBe('fail');
    expect(r.advice).toContain('restarted');
  });

  it('fails a rate far from nominal and a board that sends no samples', () => {
    expect(byId({ ...clean, samples: 2500 }).get('rate')!.status).toBe('fail');
    const none = linkChecks({ ...clean, samples: 0, deviceSeconds: 0 });
    expect(none).toHaveLength(1);
    expect(none[0]).toMatchObject({ id: 'rate', status: 'fail', value: 0 });
  });
});
