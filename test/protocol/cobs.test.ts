import { describe, it, expect } from 'vitest';
import fc from 'fast-check';
import { cobsDecodeInto, cobsEncodeBlockInPlace, cobsMaxEncodedLength } from '../../server/src/protocol/cobs.js';
import * as firmware from '../helpers/device-wire.js';

const hex = (b: Uint8Array): string => Buffer.from(b).toString('hex');
/** The product's encoder (one block, up to 254 bytes: every packet it sends) on a copy of `src` after a code slot. */
function cobsEncode(src: Uint8Array): Uint8Array {
  const buf = new Uint8Array(src.length + 1);
  buf.set(src, 1);
  cobsEncodeBlockInPlace(buf, 0, buf.length);
  return buf;
}
/** The product's decoder into a buffer as long as the input, null when it refuses. */
function cobsDecode(src: Uint8Array): Uint8Array | null {
  const dst = new Uint8Array(src.length);
  const n = cobsDecodeInto(src, dst);
  return n < 0 ? null : dst.subarray(0, n);
}

describe('COBS', () => {
  it('encodes the textbook examples', () => {
    expect(hex(cobsEncode(Uint8Array.of()))).toBe('01');
    expect(hex(cobsEncode(Uint8Array.of(0x00)))).toBe('0101');
    expect(hex(cobsEncode(Uint8Array.of(0x00, 0x00)))).toBe('010101');
    expect(hex(cobsEncode(Uint8Array.of(0x11, 0x22, 0x00, 0x33)))).toBe('0311220233');
    expect(hex(cobsEncode(Uint8Array.of(0x11, 0x00, 0x00, 0x00)))).toBe('0211010101');
  });

  it('encodes up to one full block of 254 non-zero bytes in place, and refuses more', () => {
    for (const n of [253, 254]) {
      const src = new Uint8Array(n).fill(0x42);
      const enc = cobsEncode(src);
      expect(enc.includes(0)).toBe(false);
      expect(hex(cobsDecode(enc)!)).toBe(hex(src));
    }
    // 254 non-zero bytes: one full block, code 0xFF, no implied zero.
    const enc = cobsEncode(new Uint8Array(254).fill(1));
    expect(enc[0]).toBe(0xff);
    expect(enc.length).toBe(255);
    expect(() => cobsEncode(new Uint8Array(255).fill(1))).toThrow(RangeError);
    // In place at an offset inside a larger buffer: nothing outside [start, end) is touched.
    const buf = Uint8Array.of(9, 9, 0, 0x11, 0x00, 0x33, 9);
    cobsEncodeBlockInPlace(buf, 2, 6);
    expect(hex(buf)).toBe('0909' + '02110233' + '09');
  });

  it('decodes runs of 253, 254, 255 and 508 non-zero bytes (block boundaries) and all-zero buffers of the firmware', () => {
    for (const n of [253, 254, 255, 256, 508, 509]) {
      const src = new Uint8Array(n).fill(0x42);
      const enc = firmware.cobsEncode(src);
      expect(enc.length).toBeLessThanOrEqual(cobsMaxEncodedLength(n));
      expect(hex(cobsDecode(enc)!)).toBe(hex(src));
    }
    for (const n of [1, 2, 253, 254, 255, 600]) {
      const src = new Uint8Array(n);
      expect(hex(cobsDecode(firmware.cobsEncode(src))!)).toBe(hex(src));
    }
  });

  it('round-trips random buffers up to a block and never emits 0x00', () => {
    fc.assert(
      fc.property(fc.uint8Array({ maxLength: 254 }), (src) => {
        const enc = cobsEncode(src);
        expect(enc.includes(0)).toBe(false);
        expect(enc.length).toBeLessThanOrEqual(cobsMaxEncodedLength(src.length));
        expect(hex(cobsDecode(enc)!)).toBe(hex(src));
      }),
      { numRuns: 300 },
    );
  });

  it("agrees byte for byte with the firmware's encoder and decoder (ImuCobs.cpp)", () => {
    fc.assert(
      fc.property(fc.uint8Array({ maxLength: 254 }), (src) => {
        expect(hex(cobsEncode(src))).toBe(hex(firmware.cobsEncode(src)));
      }),
      { numRuns: 300 },
    );
    fc.assert(
      fc.property(fc.uint8Array({ maxLength: 700 }), (src) => {
        expect(hex(cobsDecode(firmware.cobsEncode(src))!)).toBe(hex(src));
      }),
      { numRuns: 300 },
    );
    fc.assert(
      fc.property(fc.uint8Array({ maxLength: 80 }), (src) => {
        const ours = cobsDecode(src);
        const theirs = firmware.cobsDecode(src);
        expect(ours === null ? null : hex(ours)).toBe(theirs === null ? null : hex(theirs));
      }),
      { numRuns: 300 },
    );
  });

  it('rejects a 0x00 inside and a code running past the end', () => {
    expect(cobsDecode(Uint8Array.of(0x03, 0x11, 0x00))).toBeNull();
    expect(cobsDecode(Uint8Array.of(0x05, 0x11, 0x22))).toBeNull();
  });

  it('never writes past the destination (bounded)', () => {
    const dst = new Uint8Array(4);
    expect(cobsDecodeInto(cobsEncode(new Uint8Array(10).fill(7)), dst)).toBe(-1);
    expect(cobsDecodeInto(cobsEncode(Uint8Array.of(1, 0, 2, 0, 3)), dst)).toBe(-1);
    expect(cobsDecodeInto(cobsEncode(Uint8Array.of(1, 0, 2, 0)), dst)).toBe(4);
    fc.assert(
      fc.property(fc.uint8Array({ maxLength: 80 }), (src) => {
        const n = cobsDecodeInto(src, dst);
        expect(n).toBeLessThanOrEqual(4);
      }),
    );
  });
});
