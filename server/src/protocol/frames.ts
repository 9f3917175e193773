/**
 * Frame types of wire protocol v1 (docs/protocol.md) and their payload layouts: device→host
 * frames (sample, info, ack, log) and host→device commands. A payload is `type:u8 · body`; CRC and
 * COBS framing live in frame-encoder.ts / frame-decoder.ts. Parsers never throw: they return the
 * frame or the stable error code of why it was rejected. Builders validate and throw on misuse.
 */
import { ImuError, type ImuErrorCode } from '../errors.js';

/** Protocol version this code speaks (info frame `protocol`). */
export const PROTOCOL_VERSION = 1;
/** Versions whose sample and info layouts this code knows (docs/protocol.md, "Version rule"). */
export const SUPPORTED_PROTOCOLS: readonly number[] = Object.freeze([1]);
/** Bytes of an info payload every protocol version keeps: type, protocol, fw major, minor, patch. */
const INFO_FIXED_PREFIX = 5;

/** Full scales the MPU-9250 offers (info frame, SET_RANGES), °/s and g. */
export const GYRO_RANGES_DPS: readonly number[] = Object.freeze([250, 500, 1000, 2000]);
export const ACCEL_RANGES_G: readonly number[] = Object.freeze([2, 4, 8, 16]);
/** Sample rates SET_RATE accepts, Hz. */
export const DEVICE_RATE_MIN_HZ = 4;
export const DEVICE_RATE_MAX_HZ = 1000;
/**
 * The firmware's default full scales after reset (docs/protocol.md, "Default configuration"):
 * ±16 g and ±2000 °/s, which a head's fast moves (BROAD: beyond 10 g) do not clip.
 */
export const DEVICE_DEFAULT_GYRO_FS_DPS = 2000;
export const DEVICE_DEFAULT_ACCEL_FS_G = 16;

/** Largest payload (type + body), bytes. */
export const MAX_PAYLOAD = 64;
/** Largest decoded packet: payload + CRC, bytes. */
export const MAX_PACKET = MAX_PAYLOAD + 2;
/** Smallest decoded packet: type + CRC, bytes. */
export const MIN_PACKET = 3;

/** Frame type bytes. */
export const FRAME_SAMPLE = 0x01;
const FRAME_INFO = 0x02;
const FRAME_ACK = 0x03;
const FRAME_LOG = 0x04;
export const CMD_REQUEST_INFO = 0x10;
export const CMD_START = 0x11;
export const CMD_STOP = 0x12;
export const CMD_SET_RATE = 0x13;
export const CMD_SET_RANGES = 0x14;

/** Payload lengths (type byte included). */
export const SAMPLE_PAYLOAD_LENGTH = 26;
const INFO_PAYLOAD_LENGTH = 24;
const ACK_PAYLOAD_LENGTH = 4;

/** Sample `flags` bits. */
export const FLAG_MAG_NEW = 0x01;
export const FLAG_MAG_OVERFLOW = 0x02;
export const FLAG_I2C_ERROR = 0x04;
export const FLAG_OVERRUN = 0x08;

/** Info `status` bits. */
export const STATUS_STREAMING = 0x01;
export const STATUS_MAG_PRESENT = 0x02;
export const STATUS_IMU_OK = 0x04;
export const STATUS_MAG_16BIT = 0x08;
/** No INT edge: the device polls INT_STATUS over I2C (t_us is the poll time). */
export const STATUS_INT_POLLING = 0x10;
/** Info `status` bits 5..7: the set-up state (`SETUP_*`), see {@link infoSetupState}. */
const STATUS_SETUP_SHIFT = 5;
const STATUS_SETUP_MASK = 0xe0;

/** Set-up states (info `status` bits 5..7); non-zero: IMU_OK is clear and set-up is retried. */
export const SETUP_DONE = 0;
export const SETUP_BUS_STUCK = 1;
export const SETUP_NO_MPU = 2;
export const SETUP_WRONG_CHIP = 3;
export const SETUP_ERROR = 4;

/** Names of the set-up states, as in docs/protocol.md. */
export const SETUP_STATE_NAMES: Readonly<Record<number, string>> = Object.freeze({
  [SETUP_DONE]: 'DONE',
  [SETUP_BUS_STUCK]: 'BUS_STUCK',
  [SETUP_NO_MPU]: 'NO_MPU',
  [SETUP_WRONG_CHIP]: 'WRONG_CHIP',
  [SETUP_ERROR]: 'SETUP_ERROR',
});

/** Set-up state of an info frame (`SETUP_*`; 5..7 are reserved and unknown). */
export function infoSetupState(info: Pick<InfoFrame, 'status'>): number {
  return (info.status & STATUS_SETUP_MASK) >> STATUS_SETUP_SHIFT;
}

/** True when the device polls INT_STATUS because no INT edge arrives. */
export function infoIntPolling(info: Pick<InfoFrame, 'status'>): boolean {
  return (info.status & STATUS_INT_POLLING) !== 0;
}

/** Ack `status` values. */
export const ACK_OK = 0;
export const ACK_BAD_ARGUMENT = 1;
export const ACK_UNKNOWN_COMMAND = 2;
export const ACK_BAD_LENGTH = 3;

/** Log levels (0 is info). */
export const LOG_WARNING = 1;
export const LOG_ERROR = 2;

/** Three raw i16 counts. */
type Counts3 = [number, number, number];

/** 0x01: one raw sample. */
export interface SampleFrame {
  kind: 'sample';
  /** `FLAG_*` bits. */
  flags: number;
  /** u16 sequence number, wraps. */
  seq: number;
  /** u32 device time, µs, wraps. */
  tUs: number;
  /** Accelerometer counts, MPU axes. */
  acc: Counts3;
  /** Gyroscope counts, MPU axes. */
  gyr: Counts3;
  /** Magnetometer counts, AK8963 axes, ASA not applied. */
  mag: Counts3;
}

/** 0x02: device configuration and health. */
export interface InfoFrame {
  kind: 'info';
  protocol: number;
  /** Firmware version [major, minor, patch]. */
  fw: [number, number, number];
  whoAmI: number;
  magWia: number;
  /** `STATUS_*` bits. */
  status: number;
  /** Gyro full scale, °/s. */
  gyroFsDps: number;
  /** Accel full scale, g. */
  accelFsG: number;
  dlpfCfg: number;
  /** Output sample rate, Hz. */
  rateHz: number;
  /** AK8963 rate, Hz (0 = off). */
  magRateHz: number;
  /** AK8963 fuse-ROM sensitivity adjustment, u8 each. */
  asa: [number, number, number];
  overruns: number;
  i2cErrors: number;
}

/** 0x03: answer to a command. */
export interface AckFrame {
  kind: 'ack';
  cmd: number;
  /** `ACK_*` value. */
  status: number;
  detail: number;
}

/** 0x04: a text message from the device. */
export interface LogFrame {
  kind: 'log';
  /** `LOG_*` value. */
  level: number;
  text: string;
}

/**
 * 0x02 from a device speaking a protocol version this code does not know: only the bytes every
 * version keeps are read (docs/protocol.md, "Version rule"); nothing else is guessed.
 */
export interface UnknownInfoFrame {
  kind: 'info_unknown';
  protocol: number;
  /** Firmware version [major, minor, patch]. */
  fw: [number, number, number];
  /** Payload length, bytes (type included). */
  length: number;
}

/** Any device→host frame. */
export type DeviceFrame = SampleFrame | InfoFrame | AckFrame | LogFrame | UnknownInfoFrame;

/** The device→host frames the host itself writes (the synthetic device, the dump synthesiser). */
export type HostWrittenFrame = SampleFrame | InfoFrame | AckFrame;

/** Host→device commands. */
export type HostCommand =
  | { kind: 'request_info' }
  | { kind: 'start' }
  | { kind: 'stop' }
  | { kind: 'set_rate'; rateHz: number }
  | { kind: 'set_ranges'; gyroFsDps: number; accelFsG: number };

/** Parses a decoded payload into a frame; returns an error code instead of throwing. */
export type PayloadParser<F> = (p: Uint8Array, len: number) => F | ImuErrorCode;

const u16 = (p: Uint8Array, o: number): number => p[o] | (p[o + 1] << 8);
const i16 = (p: Uint8Array, o: number): number => ((p[o] | (p[o + 1] << 8)) << 16) >> 16;
const u32 = (p: Uint8Array, o: number): number =>
  (p[o] | (p[o + 1] << 8) | (p[o + 2] << 16) | (p[o + 3] << 24)) >>> 0;

/** Printable ASCII only; anything else shows as '?' so a corrupt log cannot inject control codes. */
function asciiText(p: Uint8Array, start: number, end: number): string {
  let s = '';
  for (let i = start; i < end; i++) {
    const c = p[i];
    s += String.fromCharCode(c >= 0x20 && c < 0x7f ? c : 0x3f);
  }
  return s;
}

/** A sample frame of zeros, to be filled by {@link parseDevicePayload}. */
export function emptySampleFrame(): SampleFrame {
  return { kind: 'sample', flags: 0, seq: 0, tUs: 0, acc: [0, 0, 0], gyr: [0, 0, 0], mag: [0, 0, 0] };
}

/** {@link parseDevicePayload}'s sample case: payload `p[0, len)` (type 0x01) into `f`, returned, or the error code. */
function parseSamplePayload(p: Uint8Array, len: number, f: SampleFrame): SampleFrame | ImuErrorCode {
  if (len !== SAMPLE_PAYLOAD_LENGTH) return 'IMU_ERR_BAD_LENGTH';
  f.flags = p[1];
  f.seq = u16(p, 2);
  f.tUs = u32(p, 4);
  const acc = f.acc, gyr = f.gyr, mag = f.mag;
  acc[0] = i16(p, 8);
  acc[1] = i16(p, 10);
  acc[2] = i16(p, 12);
  gyr[0] = i16(p, 14);
  gyr[1] = i16(p, 16);
  gyr[2] = i16(p, 18);
  mag[0] = i16(p, 20);
  mag[1] = i16(p, 22);
  mag[2] = i16(p, 24);
  return f;
}

/**
 * Parses device→host payload `p[0, len)` (type byte first). A sample frame is written into
 * `sample` when given (and that object returned: no allocation per sample), else into a new one.
 */
export function parseDevicePayload(p: Uint8Array, len: number, sample?: SampleFrame): DeviceFrame | ImuErrorCode {
  switch (p[0]) {
    case FRAME_SAMPLE:
      return parseSamplePayload(p, len, sample ?? emptySampleFrame());
    case FRAME_INFO:
      if (len >= INFO_FIXED_PREFIX && !SUPPORTED_PROTOCOLS.includes(p[1])) {
        return { kind: 'info_unknown', protocol: p[1], fw: [p[2], p[3], p[4]], length: len };
      }
      if (len !== INFO_PAYLOAD_LENGTH) return 'IMU_ERR_BAD_LENGTH';
      return {
        kind: 'info',
        protocol: p[1],
        fw: [p[2], p[3], p[4]],
        whoAmI: p[5],
        magWia: p[6],
        status: p[7],
        gyroFsDps: u16(p, 8),
        accelFsG: p[10],
        dlpfCfg: p[11],
        rateHz: u16(p, 12),
        magRateHz: p[14],
        asa: [p[15], p[16], p[17]],
        overruns: u32(p, 18),
        i2cErrors: u16(p, 22),
      };
    case FRAME_ACK:
      if (len !== ACK_PAYLOAD_LENGTH) return 'IMU_ERR_BAD_LENGTH';
      return { kind: 'ack', cmd: p[1], status: p[2], detail: p[3] };
    case FRAME_LOG:
      if (len < 2 || len > MAX_PAYLOAD) return 'IMU_ERR_BAD_LENGTH';
      return { kind: 'log', level: p[1], text: asciiText(p, 2, len) };
    default:
      return 'IMU_ERR_UNKNOWN_TYPE';
  }
}

/** Parses host→device payload `p[0, len)` (what the device, or the synthetic device, receives). */
export function parseCommandPayload(p: Uint8Array, len: number): HostCommand | ImuErrorCode {
  switch (p[0]) {
    case CMD_REQUEST_INFO:
      return len === 1 ? { kind: 'request_info' } : 'IMU_ERR_BAD_LENGTH';
    case CMD_START:
      return len === 1 ? { kind: 'start' } : 'IMU_ERR_BAD_LENGTH';
    case CMD_STOP:
      return len === 1 ? { kind: 'stop' } : 'IMU_ERR_BAD_LENGTH';
    case CMD_SET_RATE:
      return len === 3 ? { kind: 'set_rate', rateHz: u16(p, 1) } : 'IMU_ERR_BAD_LENGTH';
    case CMD_SET_RANGES:
      return len === 4 ? { kind: 'set_ranges', gyroFsDps: u16(p, 1), accelFsG: p[3] } : 'IMU_ERR_BAD_LENGTH';
    default:
      return 'IMU_ERR_UNKNOWN_TYPE';
  }
}

/**
 * {@link parseDevicePayload} writing every sample frame into one object of its own: nothing is
 * allocated per sample, and each sample frame it returns is valid only until it parses the next.
 */
export function reusingDevicePayloadParser(): PayloadParser<DeviceFrame> {
  const sample = emptySampleFrame();
  // A sample frame straight to its parser: every other frame of a stream is one.
  return (p, len) => (p[0] === FRAME_SAMPLE ? parseSamplePayload(p, len, sample) : parseDevicePayload(p, len, sample));
}

/** Command type byte of a host command. */
export function commandType(cmd: HostCommand): number {
  switch (cmd.kind) {
    case 'request_info':
      return CMD_REQUEST_INFO;
    case 'start':
      return CMD_START;
    case 'stop':
      return CMD_STOP;
    case 'set_rate':
      return CMD_SET_RATE;
    case 'set_ranges':
      return CMD_SET_RANGES;
  }
}

/** The error for field `field` (element `index` of it when given) not holding an integer in [lo, hi]. */
function badInt(v: number, lo: number, hi: number, field: string, index?: number): ImuError {
  // The name is built only here: the builders run once per frame at the sample rate.
  const name = index === undefined ? field : `${field}[${index}]`;
  return new ImuError('IMU_ERR_BAD_VALUE', `field '${name}' must be an integer in [${lo}, ${hi}], got ${v}`, { field: name, value: v });
}

// Each put checks with one integer conversion: `v` survives it unchanged exactly when it is an
// integer in the field's range (NaN, ±Infinity and fractions do not; −0 does, as an integer 0).
function putU16(p: Uint8Array, o: number, v: number, field: string, index?: number): void {
  if ((v & 0xffff) !== v) throw badInt(v, 0, 0xffff, field, index);
  p[o] = v & 0xff;
  p[o + 1] = v >>> 8;
}
function putI16(p: Uint8Array, o: number, v: number, field: string, index?: number): void {
  if ((v << 16) >> 16 !== v) throw badInt(v, -0x8000, 0x7fff, field, index);
  p[o] = v & 0xff;
  p[o + 1] = (v >> 8) & 0xff;
}
function putU32(p: Uint8Array, o: number, v: number, field: string): void {
  if (v >>> 0 !== v) throw badInt(v, 0, 0xffffffff, field);
  p[o] = v & 0xff;
  p[o + 1] = (v >>> 8) & 0xff;
  p[o + 2] = (v >>> 16) & 0xff;
  p[o + 3] = v >>> 24;
}
function putU8(p: Uint8Array, o: number, v: number, field: string, index?: number): void {
  if ((v & 0xff) !== v) throw badInt(v, 0, 0xff, field, index);
  p[o] = v;
}

/**
 * Writes the payload of sample frame `f` into `out` at `at` and returns its length
 * (SAMPLE_PAYLOAD_LENGTH): {@link buildDevicePayloadInto}'s sample case, small enough to be inlined
 * where samples are encoded. Throws `IMU_ERR_BAD_VALUE` for a field out of its wire range.
 */
export function buildSamplePayloadInto(f: SampleFrame, out: Uint8Array, at = 0): number {
  // The nine counts written out (not three calls of a helper for three): this runs for every
  // sample a dump synthesises, and calls past the inlining budget stay calls.
  const acc = f.acc, gyr = f.gyr, mag = f.mag;
  if (acc.length !== 3 || gyr.length !== 3 || mag.length !== 3) {
    const field = acc.length !== 3 ? 'acc' : gyr.length !== 3 ? 'gyr' : 'mag';
    throw new ImuError('IMU_ERR_BAD_VALUE', `field '${field}' must have 3 elements`, { field });
  }
  out[at] = FRAME_SAMPLE;
  putU8(out, at + 1, f.flags, 'flags');
  putU16(out, at + 2, f.seq, 'seq');
  putU32(out, at + 4, f.tUs, 'tUs');
  putI16(out, at + 8, acc[0], 'acc', 0);
  putI16(out, at + 10, acc[1], 'acc', 1);
  putI16(out, at + 12, acc[2], 'acc', 2);
  putI16(out, at + 14, gyr[0], 'gyr', 0);
  putI16(out, at + 16, gyr[1], 'gyr', 1);
  putI16(out, at + 18, gyr[2], 'gyr', 2);
  putI16(out, at + 20, mag[0], 'mag', 0);
  putI16(out, at + 22, mag[1], 'mag', 1);
  putI16(out, at + 24, mag[2], 'mag', 2);
  return SAMPLE_PAYLOAD_LENGTH;
}

/**
 * Writes the payload of device frame `f` into `out` at 0 and returns its length.
 * Throws `IMU_ERR_BAD_VALUE` for a field out of its wire range.
 */
export function buildDevicePayloadInto(f: HostWrittenFrame, out: Uint8Array): number {
  switch (f.kind) {
    case 'sample':
      return buildSamplePayloadInto(f, out);
    case 'info':
      out[0] = FRAME_INFO;
      putU8(out, 1, f.protocol, 'protocol');
      for (let k = 0; k < 3; k++) putU8(out, 2 + k, f.fw[k], 'fw', k);
      putU8(out, 5, f.whoAmI, 'whoAmI');
      putU8(out, 6, f.magWia, 'magWia');
      putU8(out, 7, f.status, 'status');
      putU16(out, 8, f.gyroFsDps, 'gyroFsDps');
      putU8(out, 10, f.accelFsG, 'accelFsG');
      putU8(out, 11, f.dlpfCfg, 'dlpfCfg');
      putU16(out, 12, f.rateHz, 'rateHz');
      putU8(out, 14, f.magRateHz, 'magRateHz');
      for (let k = 0; k < 3; k++) putU8(out, 15 + k, f.asa[k], 'asa', k);
      putU32(out, 18, f.overruns, 'overruns');
      putU16(out, 22, f.i2cErrors, 'i2cErrors');
      return INFO_PAYLOAD_LENGTH;
    case 'ack':
      out[0] = FRAME_ACK;
      putU8(out, 1, f.cmd, 'cmd');
      putU8(out, 2, f.status, 'status');
      putU8(out, 3, f.detail, 'detail');
      return ACK_PAYLOAD_LENGTH;
  }
}

/** Writes the payload of host command `c` into `out` at 0 and returns its length. */
export function buildCommandPayloadInto(c: HostCommand, out: Uint8Array): number {
  out[0] = commandType(c);
  switch (c.kind) {
    case 'request_info':
    case 'start':
    case 'stop':
      return 1;
    case 'set_rate':
      putU16(out, 1, c.rateHz, 'rateHz');
      return 3;
    case 'set_ranges':
      putU16(out, 1, c.gyroFsDps, 'gyroFsDps');
      putU8(out, 3, c.accelFsG, 'accelFsG');
      return 4;
  }
}
