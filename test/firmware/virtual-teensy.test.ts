/**
 * The virtual Teensy (the firmware's own sketch and core on the host, against the MPU-9250/AK8963
 * register model) behind a real pty, read with the real serialport and our decoder: it streams
 * valid frames at the commanded rate and answers SET_RATE / SET_RANGES with an ack and an info
 * frame. Rates are measured on the device's own clock (t_us), which the host's load cannot bend.
 */
import { describe, expect, it } from 'vitest';
import { SerialPort } from 'serialport';
import { FrameDecoderCore } from '../../server/src/protocol/frame-decoder.js';
import { encodeCommand } from '../../server/src/protocol/frame-encoder.js';
import {
  ACK_OK,
  CMD_REQUEST_INFO,
  CMD_SET_RANGES,
  CMD_SET_RATE,
  STATUS_IMU_OK,
  STATUS_MAG_PRESENT,
  STATUS_STREAMING,
  infoIntPolling,
  infoSetupState,
  type DeviceFrame,
  type HostCommand,
  type InfoFrame,
  type SampleFrame,
} from '../../server/src/protocol/frames.js';
import { openVirtualTeensy } from '../helpers/virtual-teensy.js';

/** A serial connection to the board that keeps every decoded frame in arrival order. */
async function connect(path: string): Promise<{
  frames: DeviceFrame[];
  decoder: FrameDecoderCore;
  send: (c: HostCommand) => void;
  waitFor: <T extends DeviceFrame>(pred: (f: DeviceFrame) => f is T, from: number, timeoutMs?: number) => Promise<[T, number]>;
  close: () => Promise<void>;
}> {
  const port = new SerialPort({ path, baudRate: 115200, autoOpen: false });
  await new Promise<void>((resolve, reject) => port.open((err) => (err ? reject(err) : resolve())));
  const decoder = new FrameDecoderCore();
  const frames: DeviceFrame[] = [];
  port.on('data', (chunk: Buffer) => decoder.push(chunk, (f) => frames.push(f)));
  const waitFor = async <T extends DeviceFrame>(
    pred: (f: DeviceFrame) => f is T,
    from: number,
    timeoutMs = 5000,
  ): Promise<[T, number]> => {
    const deadline = Date.now() + timeoutMs;
    for (;;) {
      for (let i = from; i < frames.length; i++) {
        const f = frames[i];
        if (pred(f)) return [f, i];
      }
      if (Date.now() > deadline) throw new Error(`no matching frame within ${timeoutMs} ms (${frames.length} frames)`);
      await new Promise((r) => setTimeout(r, 10));
    }
  };
  return {
    frames,
    decoder,
    send: (c) => port.write(encodeCommand(c)),
    waitFor,
    close: () => new Promise<void>((resolve) => (port.isOpen ? port.close(() => resolve()) : resolve())),
  };
}

const isInfo = (f: DeviceFrame): f is InfoFrame => f.kind === 'info';
const isSample = (f: DeviceFrame): f is SampleFrame => f.kind === 'sample';
const isAck = (cmd: number) => (f: DeviceFrame): f is Extract<DeviceFrame, { kind: 'ack' }> => f.kind === 'ack' && f.cmd === cmd;

/** Samples after index `from` until `count` are there; their rate from t_us, Hz. */
async function samplesAfter(c: Awaited<ReturnType<typeof connect>>, from: number, count: number): Promise<SampleFrame[]> {
  const deadline = Date.now() + 10_000;
  for (;;) {
    const samples = c.frames.slice(from).filter(isSample);
    if (samples.length >= count) return samples.slice(0, count);
    if (Date.now() > deadline) throw new Error(`only ${samples.length} of ${count} samples`);
    await new Promise((r) => setTimeout(r, 20));
  }
}

function rateHz(samples: SampleFrame[]): number {
  const spanUs = (samples[samples.length - 1].tUs - samples[0].tUs) >>> 0;
  const periods = (samples[samples.length - 1].seq - samples[0].seq + 65536) % 65536;
  return (periods / spanUs) * 1e6;
}

describe('virtual Teensy', () => {
  it('streams valid frames at the commanded rate and answers SET_RATE / SET_RANGES with ack + info', async () => {
    const board = await openVirtualTeensy();
    const c = await connect(board.path);
    try {
      c.send({ kind: 'request_info' });
      const [, ackAt] = await c.waitFor(isAck(CMD_REQUEST_INFO), 0);
      const [info, infoAt] = await c.waitFor(isInfo, ackAt);
      expect(info.protocol).toBe(1);
      expect(info.whoAmI).toBe(0x71);
      expect(info.magWia).toBe(0x48);
      expect(info.status & (STATUS_STREAMING | STATUS_IMU_OK | STATUS_MAG_PRESENT)).toBe(
        STATUS_STREAMING | STATUS_IMU_OK | STATUS_MAG_PRESENT,
      );
      expect(infoSetupState(info)).toBe(0);
      expect(infoIntPolling(info)).toBe(false);
      expect([info.rateHz, info.gyroFsDps, info.accelFsG]).toEqual([1000, 2000, 16]);

      // 1000 Hz on the device clock (the model's MPU clock runs 0.2 % slow, within the ±1 % of its datasheet).
      const fast = await samplesAfter(c, infoAt, 500);
      expect(rateHz(fast)).toBeGreaterThan(990);
      expect(rateHz(fast)).toBeLessThan(1005);
      // ~1 g at ±16 g: 2048 counts/g; the mag is new every 10th sample (100 Hz).
      const last = fast[fast.length - 1];
      expect(Math.hypot(...last.acc)).toBeGreaterThan(2048 * 0.9);
      expect(Math.hypot(...last.acc)).toBeLessThan(2048 * 1.1);
      const magNew = fast.filter((s) => (s.flags & 0x01) !== 0).length;
      expect(magNew).toBeGreaterThan(40);
      expect(magNew).toBeLessThan(60);

      c.send({ kind: 'set_rate', rateHz: 200 });
      const [rateAck, rateAckAt] = await c.waitFor(isAck(CMD_SET_RATE), infoAt);
      expect([rateAck.status, rateAck.detail]).toEqual([ACK_OK, 0]);
      const [rateInfo, rateInfoAt] = await c.waitFor(isInfo, rateAckAt);
      expect(rateInfo.rateHz).toBe(200);
      const slow = await samplesAfter(c, rateInfoAt, 100);
      expect(rateHz(slow.slice(2))).toBeGreaterThan(198);
      expect(rateHz(slow.slice(2))).toBeLessThan(201);

      c.send({ kind: 'set_ranges', gyroFsDps: 500, accelFsG: 8 });
      const [rangeAck, rangeAckAt] = await c.waitFor(isAck(CMD_SET_RANGES), rateInfoAt);
      expect([rangeAck.status, rangeAck.detail]).toEqual([ACK_OK, 0]);
      const [rangeInfo, rangeInfoAt] = await c.waitFor(isInfo, rangeAckAt);
      expect([rangeInfo.gyroFsDps, rangeInfo.accelFsG]).toEqual([500, 8]);
      // Every sample after that info frame is measured with the new ranges: 4096 counts/g.
      const narrow = await samplesAfter(c, rangeInfoAt, 20);
      for (const s of narrow) {
        expect(Math.hypot(...s.acc)).toBeGreaterThan(4096 * 0.9);
        expect(Math.hypot(...s.acc)).toBeLessThan(4096 * 1.1);
      }

      // Nothing malformed crossed the pty.
      const counters = c.decoder.counters;
      expect([counters.crc_errors, counters.resyncs, counters.bad_frames]).toEqual([0, 0, 0]);
    } finally {
      await c.close();
    }
  }, 30_000);
});
