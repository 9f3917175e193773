/**
 * Raw sample frames → `ImuSample` in SI units (docs/protocol.md, "Conversion to SI units"), using
 * only what the latest info frame says: no ranges are ever assumed. Time is the device clock:
 * `t` from the unwrapped u32 `t_us`, `dt` from consecutive timestamps. Problems are counted and
 * reported through `onWarning`; nothing here throws on device data.
 *
 * {@link UnitConverter.push} is the stream form both the bridge and the offline tools use, so
 * they treat device data alike:
 * - samples that arrive before the first info frame (or after {@link UnitConverter.expectInfo},
 *   on a reopened port) are held, at most MAX_HELD_SAMPLES (the oldest beyond are dropped and
 *   counted in `no_info`), and converted as soon as the info frame comes;
 * - an info frame of a protocol version this code does not know stops all conversion
 *   (IMU_ERR_PROTOCOL_VERSION; samples counted in `unsupported`) until a known one arrives;
 * - samples flagged I2C_ERROR hold stale values: they are not converted (counted in `i2c_errors`),
 *   the next good sample's dt spans the gap; OVERRUN flags are counted in `overrun_flags`;
 * - axes at full scale are marked in `clip` (counted in `clipped`).
 */
import type { ImuErrorCode } from '../errors.js';
import type { Vec3 } from '../math/vec3.js';
import type { ImuSample } from '../sample.js';
import { CLIP_ACC_X, CLIP_COUNT, CLIP_GYR_X } from '../sample.js';
import {
  ACCEL_RANGES_G,
  DEVICE_RATE_MAX_HZ,
  DEVICE_RATE_MIN_HZ,
  GYRO_RANGES_DPS,
  FLAG_I2C_ERROR,
  FLAG_MAG_NEW,
  FLAG_MAG_OVERFLOW,
  FLAG_OVERRUN,
  SUPPORTED_PROTOCOLS,
  emptySampleFrame,
  STATUS_MAG_16BIT,
  STATUS_MAG_PRESENT,
  type DeviceFrame,
  type InfoFrame,
  type SampleFrame,
  type UnknownInfoFrame,
} from './frames.js';
import { checkOption } from '../errors.js';

/** Standard gravity, m/s² per g. */
export const STANDARD_GRAVITY = 9.80665;
/** AK8963 resolution in 16-bit mode, µT/LSB. */
export const MAG_RES_16BIT_UT = 0.15;
/** AK8963 resolution in 14-bit mode, µT/LSB. */
const MAG_RES_14BIT_UT = 0.6;

/** Options of {@link UnitConverter}. */
interface UnitConverterOptions {
  /** Largest plausible sample period, s; a longer gap gets the nominal period as dt. Default 0.5. */
  maxDt?: number;
  /** Called for each problem (no info yet, bad value, time jump). */
  onWarning?: (w: ConverterWarning) => void;
}

/** A reported conversion problem. */
export interface ConverterWarning {
  code: ImuErrorCode;
  message: string;
  seq: number;
}

/** Converter counters. */
export interface ConverterCounters {
  /** Samples converted. */
  converted: number;
  /** Samples dropped because no info frame had arrived (IMU_ERR_NO_INFO). */
  no_info: number;
  /** Samples or info frames rejected for non-finite or impossible values (IMU_ERR_BAD_VALUE). */
  bad_values: number;
  /** Samples whose dt was replaced by the nominal period (IMU_ERR_TIME_JUMP). */
  time_jumps: number;
  /** Samples held until an info frame came, then converted. */
  held: number;
  /** Samples not converted because the device speaks an unknown protocol version (IMU_ERR_PROTOCOL_VERSION). */
  unsupported: number;
  /** Samples flagged I2C_ERROR by the device, not converted (IMU_ERR_I2C). */
  i2c_errors: number;
  /** Samples flagged OVERRUN: the device dropped samples before them (IMU_ERR_OVERRUN). */
  overrun_flags: number;
  /** Converted samples with at least one axis at full scale (IMU_ERR_CLIPPED). */
  clipped: number;
}

/** Defaults of {@link UnitConverterOptions}. */
const DEFAULT_UNIT_CONVERTER_OPTIONS = Object.freeze({ maxDt: 0.5 });

/** Most samples held while waiting for an info frame: one second at 1 kHz, the periodic info's period. */
export const MAX_HELD_SAMPLES = 1024;

/** Fresh zeroed converter counters. */
function emptyConverterCounters(): ConverterCounters {
  return { converted: 0, no_info: 0, bad_values: 0, time_jumps: 0, held: 0, unsupported: 0, i2c_errors: 0, overrun_flags: 0, clipped: 0 };
}

function copySampleFrame(src: SampleFrame, dst: SampleFrame): void {
  dst.flags = src.flags;
  dst.seq = src.seq;
  dst.tUs = src.tUs;
  for (let k = 0; k < 3; k++) {
    dst.acc[k] = src.acc[k];
    dst.gyr[k] = src.gyr[k];
    dst.mag[k] = src.mag[k];
  }
}

/** Converts counts to SI; see the file header. */
export class UnitConverter {
  readonly counters: ConverterCounters = emptyConverterCounters();
  private readonly maxDt: number;
  private readonly onWarning: ((w: ConverterWarning) => void) | undefined;
  private latestInfo: InfoFrame | null = null;
  // Coefficients derived once per info frame.
  private gyrScale = 0;
  private accScale = 0;
  private magScale: Vec3 = [0, 0, 0];
  private magPresent = false;
  private nominalDt = 0;
  // Clock state.
  private lastTUs = -1;
  private tSec = 0;
  private started = false;
  /** Scratch mag vector for {@link convertInto}; callers consume it before the next call. */
  private readonly magScratch: Vec3 = [0, 0, 0];
  /** `clip` of the previous converted sample. */
  private lastClip = 0;
  /** Waiting for an info frame (none yet, or the port was reopened): samples are held. */
  private awaitingInfo = true;
  /** The unknown-version info frame that stopped conversion, or null. */
  private unknownInfo: UnknownInfoFrame | null = null;
  /** Ring of held sample frames (slots allocated on first use, then reused). */
  private readonly held: SampleFrame[] = [];
  private heldStart = 0;
  private heldCount = 0;
  /**
   * The sample {@link push} hands on. `t` and `dt` start as NaN, a double: from 0 (a small integer)
   * the object changed shape at its first time, and the next converter's, made from the same
   * literal, started in the old shape, which deoptimised the conversion once more.
   */
  private readonly out: ImuSample = { seq: 0, tUs: 0, t: NaN, dt: NaN, gyr: [0, 0, 0], acc: [0, 0, 0], mag: null, flags: 0, clip: 0 };

  constructor(options: UnitConverterOptions = {}) {
    const o = { ...DEFAULT_UNIT_CONVERTER_OPTIONS, ...options };
    checkOption(Number.isFinite(o.maxDt) && o.maxDt > 0, 'maxDt', 'must be a positive number of seconds');
    this.maxDt = o.maxDt;
    this.onWarning = o.onWarning;
  }

  /** The info frame in use, or null before the first one. */
  get info(): InfoFrame | null {
    return this.latestInfo;
  }

  /** The unknown-version info frame that stopped conversion, or null while the version is known. */
  get unsupportedInfo(): UnknownInfoFrame | null {
    return this.unknownInfo;
  }

  /** Samples held now, waiting for an info frame. */
  get heldSamples(): number {
    return this.heldCount;
  }

  /**
   * The configuration may have changed without an info frame (the port was reopened: another
   * board, a reflash, a reset while unplugged): samples are held until the next info frame.
   */
  expectInfo(): void {
    this.awaitingInfo = true;
  }

  /**
   * Stream form (see the file header): info frames configure (and release held samples), sample
   * frames are converted into a reused ImuSample given to `onSample` (valid only during the call).
   * Returns what became of a sample frame: 'converted', 'held' or 'dropped'; null for other frames.
   */
  push(f: DeviceFrame, onSample: (s: ImuSample) => void): 'converted' | 'held' | 'dropped' | null {
    switch (f.kind) {
      case 'info':
        if (!this.setInfo(f)) return null;
        this.releaseHeld(onSample);
        return null;
      case 'info_unknown':
        this.setUnknownInfo(f);
        return null;
      case 'sample':
        if (this.unknownInfo !== null) {
          this.counters.unsupported++;
          return 'dropped';
        }
        if (this.awaitingInfo) {
          this.hold(f);
          return 'held';
        }
        if (this.convertInto(f, this.out)) {
          onSample(this.out);
          return 'converted';
        }
        return 'dropped';
      default:
        return null;
    }
  }

  private hold(f: SampleFrame): void {
    if (this.heldCount === MAX_HELD_SAMPLES) {
      // Full: the oldest goes (the newest are the ones the page wants).
      this.heldStart = (this.heldStart + 1) % MAX_HELD_SAMPLES;
      this.heldCount--;
      this.counters.no_info++;
      this.warn('IMU_ERR_NO_INFO', `sample dropped: no info frame yet, ranges unknown (more than ${MAX_HELD_SAMPLES} samples held)`, f.seq);
    }
    const i = (this.heldStart + this.heldCount) % MAX_HELD_SAMPLES;
    if (this.held[i] === undefined) this.held[i] = emptySampleFrame();
    copySampleFrame(f, this.held[i]);
    this.heldCount++;
  }

  private releaseHeld(onSample: (s: ImuSample) => void): void {
    while (this.heldCount > 0) {
      const f = this.held[this.heldStart];
      this.heldStart = (this.heldStart + 1) % MAX_HELD_SAMPLES;
      this.heldCount--;
      this.counters.held++;
      if (this.convertInto(f, this.out)) onSample(this.out);
    }
    this.heldStart = 0;
  }

  private setUnknownInfo(f: UnknownInfoFrame): void {
    this.unknownInfo = f;
    this.latestInfo = null;
    this.awaitingInfo = true;
    this.counters.unsupported += this.heldCount;
    this.heldCount = 0;
    this.heldStart = 0;
    this.warn(
      'IMU_ERR_PROTOCOL_VERSION',
      `device speaks protocol ${f.protocol} (firmware ${f.fw.join('.')}); this bridge knows protocol ${SUPPORTED_PROTOCOLS.join(', ')}: no sample is converted (update the bridge or flash a matching firmware)`,
      -1,
    );
  }

  /** Nominal sample period from the info frame, s (0 before any). */
  get nominalPeriod(): number {
    return this.nominalDt;
  }

  /**
   * Takes the configuration of `info`; returns false (and reports IMU_ERR_INFO_OUT_OF_SPEC, counted
   * in `bad_values`) when it is outside what an MPU-9250 can be set to: the previous configuration
   * stays in use and nothing is converted with the refused one.
   */
  setInfo(info: InfoFrame): boolean {
    const why = infoOutOfSpec(info);
    if (why !== null) {
      this.counters.bad_values++;
      this.warn('IMU_ERR_INFO_OUT_OF_SPEC', `info frame refused: ${why}; ${this.latestInfo ? 'the previous configuration stays in use' : 'samples wait for a valid one'}`, -1);
      return false;
    }
    this.latestInfo = info;
    this.unknownInfo = null;
    this.awaitingInfo = false;
    this.gyrScale = ((info.gyroFsDps / 32768) * Math.PI) / 180;
    this.accScale = (info.accelFsG / 32768) * STANDARD_GRAVITY;
    const res = info.status & STATUS_MAG_16BIT ? MAG_RES_16BIT_UT : MAG_RES_14BIT_UT;
    for (let k = 0; k < 3; k++) this.magScale[k] = res * ((info.asa[k] - 128) / 256 + 1);
    this.magPresent = (info.status & STATUS_MAG_PRESENT) !== 0;
    this.nominalDt = 1 / info.rateHz;
    return true;
  }

  /**
   * Forgets the last device timestamp (after a device reset): the next sample gets the nominal dt
   * and `t` continues from where it was, so it stays monotonic. Keeps the info frame.
   */
  resetClock(): void {
    this.lastTUs = -1;
  }

  /** Feeds any device frame: info frames configure, sample frames convert (allocating). */
  feed(frame: DeviceFrame): ImuSample | null {
    if (frame.kind === 'info') {
      this.setInfo(frame);
      return null;
    }
    return frame.kind === 'sample' ? this.convert(frame) : null;
  }

  /** Converts `f` into a new ImuSample, or null (before any info frame, or bad values). */
  convert(f: SampleFrame): ImuSample | null {
    const out: ImuSample = { seq: 0, tUs: 0, t: 0, dt: 0, gyr: [0, 0, 0], acc: [0, 0, 0], mag: null, flags: 0, clip: 0 };
    if (!this.convertInto(f, out)) return null;
    if (out.mag) out.mag = [out.mag[0], out.mag[1], out.mag[2]];
    return out;
  }

  /**
   * Allocation-free conversion into `out` (its `gyr`/`acc` arrays are overwritten; `out.mag` is
   * set to the converter's scratch vector or null, valid until the next call). Returns false and
   * leaves `out` unspecified when the sample cannot be converted.
   */
  convertInto(f: SampleFrame, out: ImuSample): boolean {
    if (f.flags & FLAG_OVERRUN) {
      this.counters.overrun_flags++;
      this.warn('IMU_ERR_OVERRUN', 'the device dropped samples before this one (OVERRUN: the host did not read fast enough)', f.seq);
    }
    if (f.flags & FLAG_I2C_ERROR) {
      this.counters.i2c_errors++;
      this.warn('IMU_ERR_I2C', 'sample skipped: the device flagged an I2C read failure (I2C_ERROR), its values are stale', f.seq);
      return false;
    }
    if (this.latestInfo === null) {
      this.counters.no_info++;
      this.warn('IMU_ERR_NO_INFO', 'sample dropped: no info frame yet, ranges unknown', f.seq);
      return false;
    }
    const g = this.gyrScale;
    const a = this.accScale;
    out.gyr[0] = f.gyr[0] * g;
    out.gyr[1] = f.gyr[1] * g;
    out.gyr[2] = f.gyr[2] * g;
    out.acc[0] = f.acc[0] * a;
    out.acc[1] = f.acc[1] * a;
    out.acc[2] = f.acc[2] * a;
    let mag: Vec3 | null = null;
    if (this.magPresent && f.flags & FLAG_MAG_NEW && !(f.flags & FLAG_MAG_OVERFLOW)) {
      mag = this.magScratch;
      const s = this.magScale;
      // AK8963 → MPU axes: x and y swapped, z flipped (docs/protocol.md).
      mag[0] = f.mag[1] * s[1];
      mag[1] = f.mag[0] * s[0];
      // Negated after the product (the same bits): −count of a 0 count is −0, which deoptimised integer code.
      mag[2] = -(f.mag[2] * s[2]);
    }
    if (!finite3(out.gyr) || !finite3(out.acc) || (mag !== null && !finite3(mag))) {
      this.counters.bad_values++;
      this.warn('IMU_ERR_BAD_VALUE', 'sample dropped: non-finite value', f.seq);
      return false;
    }
    let clip = 0;
    for (let k = 0; k < 3; k++) {
      if (f.acc[k] >= CLIP_COUNT || f.acc[k] <= -CLIP_COUNT) clip |= CLIP_ACC_X << k;
      if (f.gyr[k] >= CLIP_COUNT || f.gyr[k] <= -CLIP_COUNT) clip |= CLIP_GYR_X << k;
    }
    if (clip !== 0) {
      this.counters.clipped++;
      // Once per run of clipped samples, not per sample.
      if (this.lastClip === 0) this.warn('IMU_ERR_CLIPPED', `reading at full scale (${clipText(clip)}): the motion exceeds ±${this.latestInfo.accelFsG} g / ±${this.latestInfo.gyroFsDps} °/s; clipped axes are not trusted`, f.seq);
    }
    this.lastClip = clip;
    out.mag = mag;
    out.seq = f.seq;
    out.tUs = f.tUs;
    out.flags = f.flags;
    out.clip = clip;
    this.advanceClock(f, out);
    this.counters.converted++;
    return true;
  }

  private advanceClock(f: SampleFrame, out: ImuSample): void {
    if (this.lastTUs < 0) {
      // First sample of the stream (t = 0) or first after resetClock (t advances by one period).
      if (this.started) this.tSec += this.nominalDt;
      this.started = true;
      out.dt = this.nominalDt;
    } else {
      // Signed difference modulo 2³²: wraps of the u32 clock are transparent.
      const dUs = (f.tUs - this.lastTUs) | 0;
      const dt = dUs * 1e-6;
      if (dt > 0 && dt <= this.maxDt) {
        out.dt = dt;
        this.tSec += dt;
      } else {
        out.dt = this.nominalDt;
        // A forward gap keeps the device clock (time really passed); a backward step keeps t monotonic.
        this.tSec += dt > 0 ? dt : this.nominalDt;
        this.counters.time_jumps++;
        this.warn('IMU_ERR_TIME_JUMP', `device time jumped by ${dUs} µs; dt set to the nominal period`, f.seq);
      }
    }
    this.lastTUs = f.tUs;
    out.t = this.tSec;
  }

  private warn(code: ImuErrorCode, message: string, seq: number): void {
    this.onWarning?.({ code, message, seq });
  }
}

/** `acc x, gyr z`-style list of the clipped axes in `clip` bits. */
export function clipText(clip: number): string {
  const parts: string[] = [];
  for (let k = 0; k < 3; k++) if (clip & (CLIP_ACC_X << k)) parts.push(`acc ${'xyz'[k]}`);
  for (let k = 0; k < 3; k++) if (clip & (CLIP_GYR_X << k)) parts.push(`gyr ${'xyz'[k]}`);
  return parts.join(', ');
}

function finite3(v: Vec3): boolean {
  return Number.isFinite(v[0]) && Number.isFinite(v[1]) && Number.isFinite(v[2]);
}

/** AK8963 output rates the firmware can report, Hz (0 = no magnetometer). */
const MAG_RATES_HZ: readonly number[] = Object.freeze([0, 8, 100]);

/**
 * Why `info` is not a configuration an MPU-9250/AK8963 can have (the ranges of SET_RANGES, the
 * rates of SET_RATE, the AK8963's continuous modes), or null when it is one.
 */
function infoOutOfSpec(info: InfoFrame): string | null {
  if (!GYRO_RANGES_DPS.includes(info.gyroFsDps)) return `gyro full scale ±${info.gyroFsDps} °/s is not one of ${GYRO_RANGES_DPS.join(', ')}`;
  if (!ACCEL_RANGES_G.includes(info.accelFsG)) return `accelerometer full scale ±${info.accelFsG} g is not one of ${ACCEL_RANGES_G.join(', ')}`;
  if (!(Number.isInteger(info.rateHz) && info.rateHz >= DEVICE_RATE_MIN_HZ && info.rateHz <= DEVICE_RATE_MAX_HZ)) {
    return `sample rate ${info.rateHz} Hz is outside ${DEVICE_RATE_MIN_HZ}..${DEVICE_RATE_MAX_HZ} Hz`;
  }
  if (!MAG_RATES_HZ.includes(info.magRateHz)) return `magnetometer rate ${info.magRateHz} Hz is not one of ${MAG_RATES_HZ.join(', ')}`;
  return null;
}
