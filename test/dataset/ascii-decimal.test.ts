import { describe, it, expect } from 'vitest';
import fc from 'fast-check';
import { scanDecimal } from '../../server/src/dataset/ascii-decimal.js';

/** scanDecimal over the whole of `s`: the value when it read all of it, else NaN. */
function scan(s: string): number {
  const b = Buffer.from(s, 'latin1');
  const cur = { pos: 0 };
  const v = scanDecimal(b, cur, b.length);
  return v === v && cur.pos === b.length ? v : NaN;
}

/** Every value scanDecimal gives is Number()'s, bit for bit (NaN means: ask Number()). */
function agrees(s: string): boolean {
  const v = scan(s);
  return Number.isNaN(v) || Object.is(v, Number(s));
}

describe('scanDecimal', () => {
  it('reads plain decimals exactly as Number() does', () => {
    for (const s of ['0', '-0', '0.000000', '-0.0', '+5', '5.', '.5', '007', '0.003195698', '-42.7047', '9.850261', '285.71428571', '1e3', '1E-3', '-3.913601e-5', '9007199254740991', '0.1', '0.2', '1.3e-19']) {
      expect(Object.is(scan(s), Number(s)), s).toBe(true);
    }
  });

  it('leaves what is off the exact fast path to Number()', () => {
    for (const s of ['', '-', '.', 'e5', '1e', '1e+', 'abc', '0x10', 'Infinity', ' 1', '1 ', '9007199254740993', '0.30000000000000004', '1.3e-29', '1e400', '12345678901234567890']) {
      expect(scan(s), s).toBeNaN();
    }
  });

  it('stops at the first byte after the number', () => {
    const b = Buffer.from('-1.25e2,7');
    const cur = { pos: 0 };
    expect(scanDecimal(b, cur, b.length)).toBe(-125);
    expect(cur.pos).toBe(7);
  });

  it('agrees with Number() on random doubles in every notation', () => {
    fc.assert(
      fc.property(fc.double({ noNaN: true, noDefaultInfinity: true }), fc.integer({ min: 0, max: 12 }), (x, digits) =>
        agrees(String(x)) && agrees(x.toFixed(digits)) && agrees(x.toExponential(digits)) && agrees(x.toPrecision(digits + 1)),
      ),
      { numRuns: 5000 },
    );
  });

  it('agrees with Number() on random digit strings', () => {
    const digit = fc.constantFrom(...'0123456789');
    fc.assert(
      fc.property(fc.string({ unit: digit, maxLength: 20 }), fc.string({ unit: digit, maxLength: 20 }), fc.integer({ min: -30, max: 30 }), fc.boolean(), (a, f, e, neg) =>
        [`${a}.${f}`, `${neg ? '-' : ''}${a}${f}e${e}`, `${a}.${f}E+${Math.abs(e)}`].every(agrees),
      ),
      { numRuns: 5000 },
    );
  });
});
