/**
 * When each byte of a recorded dump was sent: splits a dump into units (binary: frames up to and
 * including their 0x00; text: lines up to and including their '\n') and gives each a play time.
 * Binary frames are timed by the device clock of the sample frames (t_us), so a replay keeps the
 * recorded pace and jitter; text lines, which carry no time, at a nominal rate.
 */
import { cobsDecodeInto } from '../protocol/cobs.js';
import { crc16 } from '../protocol/crc16.js';
import { MAX_PACKET, MIN_PACKET, parseDevicePayload } from '../protocol/frames.js';

/** What a dump holds: our framed binary protocol or the course firmware's ASCII lines. */
export type DumpFormat = 'binary' | 'text';

/** Play times of the units of a dump. */
export interface DumpSchedule {
  format: DumpFormat;
  /** Number of units. */
  count: number;
  /** End offset (exclusive) of unit i in the dump, bytes; unit i starts at `ends[i − 1]` (or 0). */
  ends: Uint32Array;
  /** Play time of unit i, s from the first sample, non-decreasing. */
  times: Float64Array;
  /** Time of the last unit, s. */
  duration: number;
  /** Typical spacing of units, s (the pause between the end and a loop's restart). */
  period: number;
}

/** A device-clock step larger than this (s) is a reset or a recording gap, not a real pause. */
const MAX_STEP_S = 1;
/** Bytes inspected by {@link detectDumpFormat}. */
const SNIFF_BYTES = 4096;

/** Binary when the start of the dump has a 0x00 (a frame delimiter; text never has one). */
export function detectDumpFormat(buf: Uint8Array): DumpFormat {
  return buf.subarray(0, SNIFF_BYTES).includes(0) ? 'binary' : 'text';
}

/** Schedule of `buf` in its detected format; text lines at `textRateHz` lines/s. */
export function scheduleDump(buf: Uint8Array, textRateHz: number): DumpSchedule {
  return detectDumpFormat(buf) === 'binary' ? scheduleBinaryDump(buf) : scheduleTextDump(buf, textRateHz);
}

/** Splits at `delimiter`; a trailing partial unit becomes a unit of its own. */
function splitEnds(buf: Uint8Array, delimiter: number): Uint32Array {
  let count = 0;
  for (let i = buf.indexOf(delimiter); i >= 0; i = buf.indexOf(delimiter, i + 1)) count++;
  const partial = buf.length > 0 && buf[buf.length - 1] !== delimiter ? 1 : 0;
  const ends = new Uint32Array(count + partial);
  let k = 0;
  for (let i = buf.indexOf(delimiter); i >= 0; i = buf.indexOf(delimiter, i + 1)) ends[k++] = i + 1;
  if (partial) ends[k] = buf.length;
  return ends;
}

/**
 * Binary dump: each frame gets the device time of the latest sample frame at or before it (the
 * first sample's time for what precedes it), unwrapped mod 2³² µs; steps over {@link MAX_STEP_S}
 * or backwards (device reset, paused recording) advance by the previous step instead.
 */
export function scheduleBinaryDump(buf: Uint8Array): DumpSchedule {
  const ends = splitEnds(buf, 0);
  const count = ends.length;
  const times = new Float64Array(count);
  const sampleAt = new Float64Array(count).fill(Number.NaN);
  const packet = new Uint8Array(MAX_PACKET);
  let prevUs = -1;
  let t = 0;
  let step = 0;
  let steps = 0;
  let stepSum = 0;
  for (let i = 0; i < count; i++) {
    const start = i === 0 ? 0 : ends[i - 1];
    const end = buf[ends[i] - 1] === 0 ? ends[i] - 1 : ends[i];
    const n = end > start ? cobsDecodeInto(buf, packet, start, end) : -1;
    if (n < MIN_PACKET || crc16(packet, 0, n - 2) !== (packet[n - 2] | (packet[n - 1] << 8))) continue;
    const frame = parseDevicePayload(packet, n - 2);
    if (typeof frame === 'string' || frame.kind !== 'sample') continue;
    if (prevUs >= 0) {
      const dUs = (frame.tUs - prevUs) >>> 0;
      const dt = dUs / 1e6;
      if (dt <= MAX_STEP_S) {
        step = dt;
        stepSum += dt;
        steps++;
      }
      t += step;
    }
    prevUs = frame.tUs;
    sampleAt[i] = t;
  }
  // Non-sample frames (info, ack, log, garbage) go out with the sample before them.
  let last = Number.NaN;
  for (let i = 0; i < count; i++) {
    if (!Number.isNaN(sampleAt[i])) last = sampleAt[i];
    times[i] = Number.isNaN(last) ? 0 : last;
  }
  const duration = count > 0 ? times[count - 1] : 0;
  return { format: 'binary', count, ends, times, duration, period: steps > 0 ? stepSum / steps : 0.001 };
}

/** Text dump: line i at i / `rateHz` s. */
export function scheduleTextDump(buf: Uint8Array, rateHz: number): DumpSchedule {
  const ends = splitEnds(buf, 0x0a);
  const count = ends.length;
  const times = new Float64Array(count);
  for (let i = 0; i < count; i++) times[i] = i / rateHz;
  return { format: 'text', count, ends, times, duration: count > 0 ? times[count - 1] : 0, period: 1 / rateHz };
}
