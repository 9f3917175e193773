/**
 * COBS (Consistent Overhead Byte Stuffing, Cheshire & Baker 1999): the encoding holds no 0x00,
 * so a single 0x00 can end each frame. Bounded: encoded length ≤ n + ⌈n/254⌉ (+1 for n = 0).
 */

/** Largest encoded length of an `n`-byte input. */
export function cobsMaxEncodedLength(n: number): number {
  return n + Math.floor(n / 254) + 1;
}

/**
 * COBS-encodes in place the bytes at `buf[start + 1, end)`, at most 254 (one block, so no byte
 * moves): each 0x00 becomes the distance to the next 0x00 (or to `end`) and `buf[start]` the
 * distance to the first. Every packet the frame encoder writes is this short (MAX_PACKET),
 * so it builds the packet where it goes on the wire and encodes it there, without a copy.
 */
export function cobsEncodeBlockInPlace(buf: Uint8Array, start: number, end: number): void {
  if (end - start > 0xff) throw new RangeError(`cobsEncodeBlockInPlace: ${end - start - 1} bytes do not fit in one block (254)`);
  let code = start;
  for (let i = start + 1; i < end; i++) {
    if (buf[i] === 0) {
      buf[code] = i - code;
      code = i;
    }
  }
  buf[code] = end - code;
}

/**
 * Decodes the frame at `src[start..]` into `dst` at 0, reading up to its 0x00 delimiter or `end`,
 * whichever comes first, so that finding the frame's end and decoding it are one pass. Returns the
 * decoded length, or −1 when the bytes read are not valid COBS (a 0x00 inside a block, a code
 * running past the stop) or would not fit in `dst`. `stop[0]` is where reading stopped: the index
 * of the first 0x00 from `start`, or `end` when there is none before it; −1 when it gave up (not
 * fitting) before either. Never writes past `dst.length`.
 */
export function cobsDecodeFrame(src: Uint8Array, dst: Uint8Array, start: number, end: number, stop: Int32Array): number {
  let i = start;
  let o = 0;
  const cap = dst.length;
  while (i < end) {
    const code = src[i];
    if (code === 0) {
      stop[0] = i;
      return o;
    }
    i++;
    const blockEnd = i + code - 1;
    if (o + (code - 1) > cap) {
      stop[0] = -1;
      return -1;
    }
    const last = blockEnd < end ? blockEnd : end;
    while (i < last) {
      const b = src[i];
      if (b === 0) {
        stop[0] = i;
        return -1;
      }
      dst[o++] = b;
      i++;
    }
    if (blockEnd > end) {
      stop[0] = end;
      return -1;
    }
    // Implied zero after a block shorter than 254, except where the frame ends (its 0x00 or `end`).
    if (code !== 0xff && i < end && src[i] !== 0) {
      if (o >= cap) {
        stop[0] = -1;
        return -1;
      }
      dst[o++] = 0;
    }
  }
  stop[0] = end;
  return o;
}

const STOP = new Int32Array(1);

/**
 * Decodes `src[start, end)` (one frame, no 0x00 delimiter) into `dst` at 0; returns the decoded
 * length, or −1 when the input is not valid COBS (a 0x00 inside, a code running past the end) or
 * would not fit in `dst`. Never writes past `dst.length`.
 */
export function cobsDecodeInto(src: Uint8Array, dst: Uint8Array, start = 0, end = src.length): number {
  const n = cobsDecodeFrame(src, dst, start, end, STOP);
  return n >= 0 && STOP[0] === end ? n : -1;
}
