/**
 * A device that spews garbage, truncated frames, bad CRCs and absurd values between good frames,
 * through `serve --port <pty>`: every good frame reaches the WebSocket client, the status counters
 * match what was injected, and no orientation message carries a non-finite number.
 */
import { describe, it, expect } from 'vitest';
import { openPtyPair } from '../helpers/pty.js';
import { cobsDecodeInto } from '../../server/src/protocol/cobs.js';
import { crc16 } from '../../server/src/protocol/crc16.js';
import { MAX_WIRE_FRAME } from '../../server/src/protocol/frame-encoder.js';
import { MAX_PACKET, MIN_PACKET, FRAME_SAMPLE } from '../../server/src/protocol/frames.js';
import { PtyDevice, infoFrame, sampleBytes, sampleFrame } from './pty-device.js';
import { startServe } from './serve-process.js';
import { connectProbe, sourceIs } from './ws-probe.js';
import { buildDevicePayload, cobsEncode, encodeDeviceFrame, encodePayload } from '../helpers/device-wire.js';

type Counter = 'crc_errors' | 'resyncs' | 'bad_frames';

/** A sample frame whose CRC is wrong (valid COBS). */
function badCrcFrame(seq: number): Buffer {
  const payload = buildDevicePayload(sampleFrame(seq));
  const packet = new Uint8Array(payload.length + 2);
  packet.set(payload);
  const c = crc16(payload) ^ 0x5a5a;
  packet[payload.length] = c & 0xff;
  packet[payload.length + 1] = c >>> 8;
  return Buffer.from([...cobsEncode(packet), 0]);
}

/** Which counter a run of bytes between two delimiters lands in (from the framing rules of docs/protocol.md). */
function classify(body: Buffer): Counter {
  const p = new Uint8Array(MAX_PACKET + 8);
  if (body.length > MAX_WIRE_FRAME) return 'resyncs';
  const len = cobsDecodeInto(body, p, 0, body.length);
  if (len < 0) return 'resyncs';
  if (len < MIN_PACKET) return 'bad_frames';
  return crc16(p, 0, len - 2) === (p[len - 2] | (p[len - 1] << 8)) ? 'bad_frames' : 'crc_errors';
}

/** Deterministic pseudo-random bytes without 0x00. */
function noise(n: number, seed: number): Buffer {
  const b = Buffer.alloc(n);
  let x = seed >>> 0 || 1;
  for (let i = 0; i < n; i++) {
    x ^= x << 13;
    x ^= x >>> 17;
    x ^= x << 5;
    b[i] = ((x >>> 0) % 255) + 1;
  }
  return b;
}

describe('serve --port: a device sending garbage between good frames', () => {
  it('delivers every good frame, counts each injected fault once, never emits NaN', async () => {
    const pair = await openPtyPair();
    const serve = await startServe(['--port', pair.a, '--filter', 'vqf']);
    const probe = await connectProbe(serve.wsUrl, serve.origin);
    await probe.waitFor(sourceIs('open'), 'source open');
    expect((await probe.command('setCompare', { filters: ['madgwick', 'mahony', 'complementary'] })).ok).toBe(true);

    const parts: Buffer[] = [infoFrame()];
    const expected: Record<Counter, number> = { crc_errors: 0, resyncs: 0, bad_frames: 0 };
    const good: number[] = [];
    const inject = (bytes: Buffer, as: Counter): void => {
      parts.push(bytes);
      expected[as]++;
    };
    let seq = 0;
    for (let k = 0; k < 60; k++) {
      for (let j = 0; j < 5; j++) {
        good.push(seq);
        parts.push(sampleBytes(seq++));
      }
      switch (k % 6) {
        case 0: // bad CRC of the next seq, then the good frame
          inject(badCrcFrame(seq), 'crc_errors');
          break;
        case 1: { // a frame cut short, then the delimiter
          const w = sampleBytes(9999);
          const cut = w.subarray(0, 7 + (k % 11));
          inject(Buffer.concat([cut, Buffer.from([0])]), classify(cut));
          break;
        }
        case 2: // a long run of noise without a delimiter
          inject(Buffer.concat([noise(400 + k, k + 1), Buffer.from([0])]), 'resyncs');
          break;
        case 3: { // short noise
          const n = noise(5 + k, 7 * k + 3);
          inject(Buffer.concat([n, Buffer.from([0])]), classify(n));
          break;
        }
        case 4: // valid CRC, unknown frame type
          inject(encodePayload(Uint8Array.of(0x7e, 1, 2, 3)), 'bad_frames');
          break;
        case 5: // valid CRC, sample type with a short body
          inject(encodePayload(Uint8Array.of(FRAME_SAMPLE, 1, 2, 3, 4)), 'bad_frames');
          break;
      }
    }
    // Absurd values: saturated counts, a 40 s time jump, time going backwards; all are frames.
    const absurd = [
      sampleFrame(seq, 0, { acc: [-32768, -32768, -32768], gyr: [-32768, -32768, -32768], mag: [-32768, -32768, -32768], flags: 1 }),
      sampleFrame(seq + 1, 0, { acc: [32767, 32767, 32767], gyr: [32767, -32768, 32767], mag: [32767, 32767, 32767], flags: 1 }),
      sampleFrame(seq + 2, 40_000_000),
      sampleFrame(seq + 3, -10_000_000 + 0x100000000),
      sampleFrame(seq + 4, 0, { acc: [0, 0, 0], mag: [0, 0, 0], flags: 1 }),
    ];
    for (const f of absurd) parts.push(encodeDeviceFrame(f));
    seq += absurd.length;
    for (let j = 0; j < 200; j++) {
      good.push(seq);
      parts.push(sampleBytes(seq++));
    }
    const dev = await PtyDevice.open(pair.b);
    await dev.write(Buffer.concat(parts), 700);
    await probe.waitFor((m) => m.type === 'orientation' && m.seq === seq - 1, `orientation seq ${seq - 1}`);
    await dev.close();

    const received = probe.orientations();
    const got = new Set(received.map((o) => o.seq));
    expect(good.filter((s) => !got.has(s))).toEqual([]);
    const st = (await probe.command('getStatus')).result as { counters: Record<string, number> };
    expect({ crc_errors: st.counters.crcErrors, resyncs: st.counters.resyncs, bad_frames: st.counters.badFrames }).toEqual(expected);
    expect(st.counters.samples).toBe(good.length + absurd.length);
    expect(st.counters.lost).toBe(0);
    expect(st.counters.bytes).toBe(dev.bytes().length);
    const numbers = (v: unknown): number[] => (Array.isArray(v) ? v.flatMap(numbers) : typeof v === 'object' && v !== null ? Object.values(v).flatMap(numbers) : [v as number]);
    for (const o of received) {
      expect(Object.keys(o.compare as object)).toHaveLength(3);
      for (const key of ['q', 'rate', 'compare', 'flat'] as const) {
        const xs = numbers(o[key]);
        expect(xs.every((x) => typeof x === 'number' && Number.isFinite(x)), `${key} of seq ${o.seq}: ${JSON.stringify(o[key])}`).toBe(true);
      }
    }
    // Tracking goes on after the absurd samples: the last messages are unit quaternions.
    const last = received.at(-1)!.q as number[];
    expect(Math.hypot(...last)).toBeCloseTo(1, 6);
    expect(serve.running).toBe(true);
  }, 20_000);
});
