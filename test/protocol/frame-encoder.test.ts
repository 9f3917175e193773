import { describe, it, expect } from 'vitest';
import { cobsDecode } from '../../server/src/protocol/cobs.js';
import { crc16 } from '../../server/src/protocol/crc16.js';
import { encodeCommand, encodeDeviceFrame, encodePayload, FrameEncoder, MAX_WIRE_FRAME } from '../../server/src/protocol/frame-encoder.js';
import { buildDevicePayload } from '../../server/src/protocol/frames.js';
import { makeInfo, makeSample } from './make-frames.js';

describe('frame encoder', () => {
  it('frames as COBS(payload · crc16le) · 0x00', () => {
    const f = makeSample(7);
    const wire = encodeDeviceFrame(f);
    expect(wire.length).toBe(30); // docs: 30 bytes on the wire
    expect(wire[wire.length - 1]).toBe(0);
    expect(wire.subarray(0, -1).includes(0)).toBe(false);
    const packet = cobsDecode(wire.subarray(0, -1))!;
    const payload = buildDevicePayload(f);
    expect(Buffer.from(packet.subarray(0, -2)).equals(Buffer.from(payload))).toBe(true);
    const c = crc16(payload);
    expect([packet[packet.length - 2], packet[packet.length - 1]]).toEqual([c & 0xff, c >>> 8]);
  });

  it('encodes a command; REQUEST_INFO is a fixed 4-byte frame', () => {
    const c = crc16(Uint8Array.of(0x10));
    const expected = Buffer.from([4, 0x10, c & 0xff, c >>> 8, 0]);
    expect(encodeCommand({ kind: 'request_info' }).equals(expected)).toBe(true);
  });

  it('writes into a caller buffer at an offset without touching other bytes', () => {
    const enc = new FrameEncoder();
    const dst = new Uint8Array(2 * MAX_WIRE_FRAME).fill(0xaa);
    const n = enc.encodeDeviceFrameInto(makeInfo(), dst, 5);
    expect(Buffer.from(dst.subarray(5, 5 + n)).equals(encodeDeviceFrame(makeInfo()))).toBe(true);
    expect(dst.subarray(0, 5).every((b) => b === 0xaa)).toBe(true);
    expect(dst.subarray(5 + n).every((b) => b === 0xaa)).toBe(true);
  });

  it('rejects empty and over-long payloads with IMU_ERR_BAD_LENGTH', () => {
    expect(() => encodePayload(new Uint8Array(0))).toThrow(expect.objectContaining({ code: 'IMU_ERR_BAD_LENGTH' }));
    expect(() => encodePayload(new Uint8Array(65).fill(4))).toThrow(expect.objectContaining({ code: 'IMU_ERR_BAD_LENGTH' }));
  });
});
