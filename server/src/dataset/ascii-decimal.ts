/**
 * Decimal numbers read straight from ASCII bytes, for bulk CSV parsing without a string per field.
 * Only the exact fast path (Clinger 1990) is taken here: a mantissa below 2^53 scaled by at most
 * 10^22 is one correctly rounded IEEE operation, so the result equals `Number(text)` bit for bit.
 * Anything else (more digits, larger exponents, hex, Infinity) gives NaN, so that the caller
 * falls back to `Number()` on the text.
 */

const POW10 = Array.from({ length: 23 }, (_, i) => Number(`1e${i}`));
const MAX_EXACT = 2 ** 53;

/** A read position in a byte buffer. */
export interface ByteCursor {
  pos: number;
}

/**
 * Reads `[+-]digits[.digits][(e|E)[+-]digits]` from `b` at `cur.pos` (not beyond `end`) and
 * leaves `cur.pos` on the first byte after it. Returns NaN when there is no number there or it is
 * off the exact fast path (then `cur.pos` is unspecified).
 */
export function scanDecimal(b: Uint8Array, cur: ByteCursor, end: number): number {
  let i = cur.pos;
  let neg = false;
  if (i < end) {
    const c = b[i];
    if (c === 0x2d) {
      neg = true;
      i++;
    } else if (c === 0x2b) i++;
  }
  let m = 0;
  let d = 0;
  const intStart = i;
  while (i < end && (d = b[i] - 0x30) >>> 0 <= 9) {
    m = m * 10 + d;
    i++;
  }
  let digits = i - intStart;
  let scale = 0;
  if (i < end && b[i] === 0x2e) {
    const fracStart = ++i;
    while (i < end && (d = b[i] - 0x30) >>> 0 <= 9) {
      m = m * 10 + d;
      i++;
    }
    scale = i - fracStart;
    digits += scale;
  }
  if (digits === 0) return NaN;
  let exp = 0;
  if (i < end && (b[i] | 0x20) === 0x65) {
    i++;
    let expNeg = false;
    if (i < end && (b[i] === 0x2d || b[i] === 0x2b)) expNeg = b[i++] === 0x2d;
    const from = i;
    while (i < end && (d = b[i] - 0x30) >>> 0 <= 9) {
      if (exp < 1e6) exp = exp * 10 + d;
      i++;
    }
    if (i === from) return NaN;
    if (expNeg) exp = -exp;
  }
  cur.pos = i;
  // A mantissa ≥ 2^53 may already be rounded: left to Number().
  if (m >= MAX_EXACT) return NaN;
  const e = exp - scale;
  let v: number;
  if (e === 0 || m === 0) v = m;
  else if (e > 0 && e <= 22) v = m * POW10[e];
  else if (e < 0 && e >= -22) v = m / POW10[-e];
  else return NaN;
  return neg ? -v : v;
}
