/**
 * Raw sample frames → `ImuSample` in SI units (docs/protocol.md, "Conversion to SI units"), using
 * only what the latest info frame says: no ranges are ever assumed. Time is the device clock:
 * `t` from the unwrapped u32 `t_us`, `dt` from consecutive timestamps. Problems are counted and
 * reported through `onWarning`; nothing here throws on device data.
 */
import type { ImuErrorCode } from '../errors.js';
import type { Vec3 } from '../math/vec3.js';
import type { ImuSample } from '../sample.js';
import {
  FLAG_MAG_NEW,
  FLAG_MAG_OVERFLOW,
  STATUS_MAG_16BIT,
  STATUS_MAG_PRESENT,
  type DeviceFrame,
  type InfoFrame,
  type SampleFrame,
} from './frames.js';
import { checkOption } from '../errors.js';

/** Standard gravity, m/s² per g. */
export const STANDARD_GRAVITY = 9.80665;
/** AK8963 resolution in 16-bit mode, µT/LSB. */
export const MAG_RES_16BIT_UT = 0.15;
/** AK8963 resolution in 14-bit mode, µT/LSB. */
export const MAG_RES_14BIT_UT = 0.6;

/** Options of {@link UnitConverter}. */
export interface UnitConverterOptions {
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
}

/** Defaults of {@link UnitConverterOptions}. */
export const DEFAULT_UNIT_CONVERTER_OPTIONS = Object.freeze({ maxDt: 0.5 });

/** Converts counts to SI; see the file header. */
export class UnitConverter {
  readonly counters: ConverterCounters = { converted: 0, no_info: 0, bad_values: 0, time_jumps: 0 };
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

  /** Nominal sample period from the info frame, s (0 before any). */
  get nominalPeriod(): number {
    return this.nominalDt;
  }

  /** Takes the configuration of `info`; returns false (and reports) when its values are impossible. */
  setInfo(info: InfoFrame): boolean {
    if (!(info.gyroFsDps > 0 && info.accelFsG > 0 && info.rateHz > 0)) {
      this.counters.bad_values++;
      this.warn('IMU_ERR_BAD_VALUE', `info frame ignored: gyro_fs ${info.gyroFsDps}, accel_fs ${info.accelFsG}, rate ${info.rateHz}`, -1);
      return false;
    }
    this.latestInfo = info;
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
    const out: ImuSample = { seq: 0, tUs: 0, t: 0, dt: 0, gyr: [0, 0, 0], acc: [0, 0, 0], mag: null, flags: 0 };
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
      mag[2] = -f.mag[2] * s[2];
    }
    if (!finite3(out.gyr) || !finite3(out.acc) || (mag !== null && !finite3(mag))) {
      this.counters.bad_values++;
      this.warn('IMU_ERR_BAD_VALUE', 'sample dropped: non-finite value', f.seq);
      return false;
    }
    out.mag = mag;
    out.seq = f.seq;
    out.tUs = f.tUs;
    out.flags = f.flags;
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

function finite3(v: Vec3): boolean {
  return Number.isFinite(v[0]) && Number.isFinite(v[1]) && Number.isFinite(v[2]);
}
