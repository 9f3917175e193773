/** Wire bytes of a simulated 1 kHz device for benchmarks: an info frame and sample frames by seq. */
import { FrameEncoder, MAX_WIRE_FRAME } from '../../server/src/protocol/frame-encoder.js';
import {
  PROTOCOL_VERSION,
  STATUS_IMU_OK,
  STATUS_MAG_16BIT,
  STATUS_MAG_PRESENT,
  STATUS_STREAMING,
  FLAG_MAG_NEW,
  type InfoFrame,
  type SampleFrame,
} from '../../server/src/protocol/frames.js';

/** The info frame of a default-configured device at `rateHz`. */
export function benchInfo(rateHz = 1000): InfoFrame {
  return {
    kind: 'info', protocol: PROTOCOL_VERSION, fw: [0, 0, 0], whoAmI: 0x71, magWia: 0x48,
    status: STATUS_STREAMING | STATUS_MAG_PRESENT | STATUS_IMU_OK | STATUS_MAG_16BIT,
    gyroFsDps: 2000, accelFsG: 4, dlpfCfg: 1, rateHz, magRateHz: 100, asa: [128, 128, 128], overruns: 0, i2cErrors: 0,
  };
}

const enc = new FrameEncoder();
const scratch = Buffer.alloc(MAX_WIRE_FRAME);
const f: SampleFrame = { kind: 'sample', flags: 0, seq: 0, tUs: 0, acc: [0, 0, 8192], gyr: [0, 0, 0], mag: [100, 200, -300] };

/** Wire bytes of sample `i` (seq i mod 65536, t_us i·1000) with a slow rotation about z. */
export function sampleBytes(i: number): Buffer {
  f.seq = i & 0xffff;
  f.tUs = (i * 1000) % 0x100000000;
  f.gyr[2] = Math.round(500 * Math.sin(i / 500));
  f.flags = i % 10 === 0 ? FLAG_MAG_NEW : 0;
  const n = enc.encodeDeviceFrameInto(f, scratch, 0);
  return Buffer.from(scratch.subarray(0, n));
}

/** Wire bytes of the info frame. */
export function infoBytes(rateHz = 1000): Buffer {
  const n = enc.encodeDeviceFrameInto(benchInfo(rateHz), scratch, 0);
  return Buffer.from(scratch.subarray(0, n));
}
