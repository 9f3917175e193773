/**
 * Frame → wire bytes: `COBS(payload · crc16le(payload)) · 0x00` (docs/protocol.md). Used by the
 * dump synthesiser, the synthetic device and the host's command sender.
 */
import { cobsEncodeBlockInPlace, cobsMaxEncodedLength } from './cobs.js';
import { crc16 } from './crc16.js';
import {
  buildCommandPayloadInto,
  buildDevicePayloadInto,
  buildSamplePayloadInto,
  MAX_PACKET,
  MAX_PAYLOAD,
  type HostCommand,
  type HostWrittenFrame,
  type SampleFrame,
} from './frames.js';
import { ImuError } from '../errors.js';

/** Longest frame on the wire: COBS of the largest packet plus the delimiter, bytes. */
export const MAX_WIRE_FRAME = cobsMaxEncodedLength(MAX_PACKET) + 1;

/** Reusable encoder: `encode*Into` write into a caller's buffer without allocating. */
export class FrameEncoder {
  private readonly packet = new Uint8Array(MAX_PACKET);

  /** Wire bytes of payload `payload[0, len)` into `dst` at `offset` (room for MAX_WIRE_FRAME); returns the bytes written. */
  encodePayloadInto(payload: Uint8Array, len: number, dst: Uint8Array, offset = 0): number {
    if (len < 1 || len > MAX_PAYLOAD || len > payload.length) {
      throw new ImuError('IMU_ERR_BAD_LENGTH', `payload length ${len} outside 1..${MAX_PAYLOAD}`, { len });
    }
    dst.set(payload.subarray(0, len), offset + 1);
    return packetInPlace(dst, offset, len);
  }

  /** Wire bytes of device frame `f` into `dst` at `offset` (room for MAX_WIRE_FRAME); returns bytes written. */
  encodeDeviceFrameInto(f: HostWrittenFrame, dst: Uint8Array, offset = 0): number {
    if (f.kind === 'sample') return this.encodeSampleInto(f, dst, offset);
    const len = buildDevicePayloadInto(f, this.packet);
    return this.encodePayloadInto(this.packet, len, dst, offset);
  }

  /**
   * Wire bytes of sample frame `f` into `dst` at `offset` (room for MAX_WIRE_FRAME); returns bytes
   * written. The payload is built in its place on the wire and encoded there (every frame of a
   * synthesised dump comes here).
   */
  encodeSampleInto(f: SampleFrame, dst: Uint8Array, offset = 0): number {
    return packetInPlace(dst, offset, buildSamplePayloadInto(f, dst, offset + 1));
  }

  /** Wire bytes of host command `c` into `dst` at `offset`; returns bytes written. */
  encodeCommandInto(c: HostCommand, dst: Uint8Array, offset = 0): number {
    const len = buildCommandPayloadInto(c, this.packet);
    return this.encodePayloadInto(this.packet, len, dst, offset);
  }
}

/**
 * The payload of `len` bytes at `dst[offset + 1, …)` made into its frame where it lies: CRC after
 * it, COBS in place (a packet is one COBS block: MAX_PACKET < 254), the delimiter; returns the
 * frame's length.
 */
function packetInPlace(dst: Uint8Array, offset: number, len: number): number {
  const p = offset + 1;
  const c = crc16(dst, p, p + len);
  dst[p + len] = c & 0xff;
  dst[p + len + 1] = c >>> 8;
  const end = p + len + 2;
  cobsEncodeBlockInPlace(dst, offset, end);
  dst[end] = 0;
  return end + 1 - offset;
}

const shared = new FrameEncoder();

/** Wire bytes of host command `c` as a new Buffer. */
export function encodeCommand(c: HostCommand): Buffer {
  const out = Buffer.alloc(MAX_WIRE_FRAME);
  return out.subarray(0, shared.encodeCommandInto(c, out));
}
