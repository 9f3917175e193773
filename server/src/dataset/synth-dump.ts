/**
 * Dataset trial → raw dump, byte for byte what our firmware would send for that motion: a 0x00
 * flush, an info frame at start and every second of device time, then one sample frame per
 * trial row with counts quantised (and saturated) at the configured ranges and the magnetometer
 * in AK8963 axes and counts (inverse of the host's remap and ASA). Replays and tests use it so the
 * whole decode path runs on real motion.
 */
import { checkOption } from '../errors.js';
import {
  ACCEL_RANGES_G,
  DEVICE_DEFAULT_ACCEL_FS_G,
  DEVICE_DEFAULT_GYRO_FS_DPS,
  GYRO_RANGES_DPS,
  FLAG_MAG_NEW,
  FLAG_MAG_OVERFLOW,
  PROTOCOL_VERSION,
  STATUS_IMU_OK,
  STATUS_MAG_16BIT,
  STATUS_MAG_PRESENT,
  STATUS_STREAMING,
  emptySampleFrame,
  type InfoFrame,
} from '../protocol/frames.js';
import { FrameEncoder, MAX_WIRE_FRAME } from '../protocol/frame-encoder.js';
import { MAG_RES_16BIT_UT, STANDARD_GRAVITY } from '../protocol/unit-converter.js';
import type { Trial } from './trial-reader.js';

/** Options of {@link synthDump}. */
export interface SynthDumpOptions {
  /** Info frame `rate_hz`, Hz; default the trial's rate rounded. */
  rateHz?: number;
  /** Gyro full scale, °/s (250, 500, 1000, 2000); default the firmware's (DEVICE_DEFAULT_GYRO_FS_DPS, 2000). */
  gyroFsDps?: number;
  /** Accel full scale, g (2, 4, 8, 16); default the firmware's (DEVICE_DEFAULT_ACCEL_FS_G, 16). */
  accelFsG?: number;
  /** AK8963 sensitivity adjustment (u8 each); default [128, 128, 128] (factor 1). */
  asa?: [number, number, number];
}

/** Defaults of {@link SynthDumpOptions} (rateHz: from the trial). */
const DEFAULT_SYNTH_DUMP_OPTIONS = Object.freeze({
  gyroFsDps: DEVICE_DEFAULT_GYRO_FS_DPS,
  accelFsG: DEVICE_DEFAULT_ACCEL_FS_G,
  asa: Object.freeze([128, 128, 128]) as readonly number[],
});

/** Firmware version the synthesised info frames report; 0.0.0 marks a dump that no device sent. */
const SYNTH_FW_VERSION: [number, number, number] = [0, 0, 0];

const INFO_PERIOD_US = 1_000_000;
/** AK8963 16-bit output range (HOFL is set beyond it). */
const AK_MAX = 32760;

/**
 * Counts of `v` at `scale`, saturated to i16, and −0 (Math.round of a small negative) as 0: a −0 in
 * the frame's count arrays turns them, and every array from their allocation site (the decoder's
 * frames too), into arrays of doubles, which deoptimised the encoder and the decoder.
 */
function quantise(v: number, scale: number): number {
  const c = Math.round(v / scale);
  return c > 32767 ? 32767 : c < -32768 ? -32768 : c === 0 ? 0 : c;
}

/** The info frame a synthesised dump starts with. */
export function synthInfoFrame(trial: Trial, options: SynthDumpOptions = {}): InfoFrame {
  const o = resolve(trial, options);
  return {
    kind: 'info',
    protocol: PROTOCOL_VERSION,
    fw: [...SYNTH_FW_VERSION],
    whoAmI: 0x71,
    magWia: 0x48,
    status: STATUS_STREAMING | STATUS_MAG_PRESENT | STATUS_IMU_OK | STATUS_MAG_16BIT,
    gyroFsDps: o.gyroFsDps,
    accelFsG: o.accelFsG,
    dlpfCfg: 1,
    rateHz: o.rateHz,
    magRateHz: 100,
    asa: [o.asa[0], o.asa[1], o.asa[2]],
    overruns: 0,
    i2cErrors: 0,
  };
}

/** Synthesises the raw dump of `trial` (see the file header). */
export function synthDump(trial: Trial, options: SynthDumpOptions = {}): Buffer {
  const parts: Buffer[] = [];
  synthDumpChunks(trial, options, { push: (bytes) => void parts.push(Buffer.from(bytes)) });
  return Buffer.concat(parts);
}

/**
 * What takes a dump's pieces: an object with a method (a `DeviceSession`, say) rather than a
 * function, because a function made per call (a closure per trial) is a new call target for the
 * compiled loop each time, which deoptimised it.
 */
export interface ChunkSink {
  /** A piece of the dump; `bytes` is valid only during the call. */
  push(bytes: Uint8Array): void;
}

/** Bytes {@link synthDumpChunks} hands on at most at a time: a serial read's size. */
const SYNTH_CHUNK_BYTES = 4096;

/**
 * The dump {@link synthDump} gives, in pieces of at most SYNTH_CHUNK_BYTES, each ending where a
 * frame ends, to `sink.push` (one reused buffer: valid only during the call). A consumer that
 * decodes as it goes (eval) never holds the whole dump.
 */
export function synthDumpChunks(trial: Trial, options: SynthDumpOptions, sink: ChunkSink): void {
  const info = synthInfoFrame(trial, options);
  const out = new Uint8Array(SYNTH_CHUNK_BYTES);
  const enc = new FrameEncoder();
  let o = 0;
  out[o++] = 0x00; // the firmware's start-up flush of a half frame at the host
  o += enc.encodeDeviceFrameInto(info, out, o);
  if (trial.length === 0) sink.push(out.subarray(0, o));
  else synthRows(trial, info, enc, out, o, sink);
}

/**
 * The rows of `trial` as frames after the `o` bytes in `out`, handed on in pieces (see
 * {@link synthDumpChunks}). A function of its own, holding only the loop: compiled while the loop
 * runs (on the stack), a function also holds code run once per trial, which has no type feedback
 * yet and deoptimised it on the next trial. And every path runs in the first rows, the last
 * piece's hand-on included: code the loop reaches late (or after it) deoptimised it too.
 */
function synthRows(trial: Trial, info: InfoFrame, enc: FrameEncoder, out: Uint8Array, o: number, sink: ChunkSink): void {
  const n = trial.length;
  // Room for an info frame and a sample frame after any piece not yet handed on.
  const full = SYNTH_CHUNK_BYTES - 2 * MAX_WIRE_FRAME;
  const gScale = ((info.gyroFsDps / 32768) * Math.PI) / 180;
  const aScale = (info.accelFsG / 32768) * STANDARD_GRAVITY;
  const mScale0 = magScale(info.asa[0]), mScale1 = magScale(info.asa[1]), mScale2 = magScale(info.asa[2]);
  const f = emptySampleFrame();
  const g = trial.gyr, a = trial.acc, m = trial.mag, t = trial.t;
  let lastInfoUs = Math.round(t[0] * 1e6);
  let magOverflow = false;
  for (let i = 0; i < n; i++) {
    const tUsAbs = Math.round(t[i] * 1e6);
    if (i > 0 && tUsAbs - lastInfoUs >= INFO_PERIOD_US) {
      o += enc.encodeDeviceFrameInto(info, out, o);
      lastInfoUs = tUsAbs;
    }
    const k = 3 * i;
    for (let c = 0; c < 3; c++) {
      f.gyr[c] = quantise(g[k + c], gScale);
      f.acc[c] = quantise(a[k + c], aScale);
    }
    let flags = 0;
    const magNew = i === 0 || m[k] !== m[k - 3] || m[k + 1] !== m[k - 2] || m[k + 2] !== m[k - 1];
    if (magNew) {
      // MPU → AK8963 axes, the inverse of m_x = m_ak_y, m_y = m_ak_x, m_z = −m_ak_z.
      const ax = Math.round(m[k + 1] / mScale0);
      const ay = Math.round(m[k] / mScale1);
      const az = Math.round(-m[k + 2] / mScale2);
      magOverflow = Math.abs(ax) > AK_MAX || Math.abs(ay) > AK_MAX || Math.abs(az) > AK_MAX;
      f.mag[0] = clampAk(ax);
      f.mag[1] = clampAk(ay);
      f.mag[2] = clampAk(az);
      flags |= FLAG_MAG_NEW;
    }
    // Like the firmware: the overflow flag sticks until the next good magnetometer sample.
    if (magOverflow) flags |= FLAG_MAG_OVERFLOW;
    f.flags = flags;
    f.seq = i & 0xffff;
    f.tUs = tUsAbs >>> 0; // the u32 clock's wrap: an integer mod 2^32 (ToUint32), negative ones too
    o += enc.encodeSampleInto(f, out, o);
    if (o > full || i === n - 1) {
      sink.push(out.subarray(0, o));
      o = 0;
    }
  }
}

/** µT per AK8963 count in 16-bit mode at sensitivity adjustment `asa`. */
function magScale(asa: number): number {
  return MAG_RES_16BIT_UT * ((asa - 128) / 256 + 1);
}

/** `c` saturated to the AK8963's range, −0 as 0 (see {@link quantise}). */
function clampAk(c: number): number {
  return c > AK_MAX ? AK_MAX : c < -AK_MAX ? -AK_MAX : c === 0 ? 0 : c;
}

function resolve(
  trial: Trial,
  options: SynthDumpOptions,
): { rateHz: number; gyroFsDps: number; accelFsG: number; asa: readonly number[] } {
  const o = { ...DEFAULT_SYNTH_DUMP_OPTIONS, rateHz: Math.round(trial.rateHz), ...options };
  checkOption(Number.isInteger(o.rateHz) && o.rateHz >= 1 && o.rateHz <= 65535, 'rateHz', 'must be an integer in 1..65535 Hz');
  checkOption(GYRO_RANGES_DPS.includes(o.gyroFsDps), 'gyroFsDps', `must be ${GYRO_RANGES_DPS.join(', ')} °/s`);
  checkOption(ACCEL_RANGES_G.includes(o.accelFsG), 'accelFsG', `must be ${ACCEL_RANGES_G.join(', ')} g`);
  checkOption(
    o.asa.length === 3 && o.asa.every((a) => Number.isInteger(a) && a >= 0 && a <= 255),
    'asa',
    'must be three integers in 0..255',
  );
  return o;
}
