/**
 * The calibration step of the live path: applies the device's stored calibration, measures the
 * gyro bias at start-up while the device is still, and runs the page's bias and magnetometer
 * calibrations. Results are stored per USB serial number when the source knows one.
 */
import { ImuError, type ImuErrorCode } from '../errors.js';
import type { Vec3 } from '../math/vec3.js';
import { CLIP_GYR, type ImuSample } from '../sample.js';
import { applyCalibration, IDENTITY_CALIBRATION, type DeviceCalibration } from '../calibration/calibration.js';
import type { CalibrationStore } from '../calibration/calibration-store.js';
import { StartupGyroBias } from '../calibration/gyro-bias.js';
import { fitEllipsoid, MIN_ELLIPSOID_POINTS, type EllipsoidFit } from '../calibration/ellipsoid-fit.js';
import type { LogLevel } from '../contract/ws-messages.js';

/** Largest number of magnetometer points kept for one fit (100 Hz × 200 s). */
const MAX_MAG_POINTS = 20_000;

/** `status.calibration` of the status message. */
export interface CalibrationStatus {
  /** USB serial the calibration belongs to, or null (not stored). */
  serial: string | null;
  gyroBias: Vec3;
  magOffset: Vec3;
  magSoftIron: number[][];
  /** Start-up bias: still measuring, or done. */
  startupBias: 'collecting' | 'moving' | 'done' | 'off';
  /** Magnetometer points collected while a mag calibration runs, else null. */
  magCalPoints: number | null;
  /**
   * While a mag calibration runs: fraction 0..1 of directions the points reach, the measure of
   * `fitEllipsoid` (0 until a fit is possible), else null.
   */
  magCalCoverage: number | null;
  /** When the calibration in use last changed, ISO 8601; null while it is the identity (never calibrated). */
  updated: string | null;
}

/** Magnetometer calibration result (reply of `mag_cal_stop`). */
export interface MagCalResult extends EllipsoidFit {
  points: number;
  stored: boolean;
}

interface BiasRequest {
  est: StartupGyroBias;
  resolve: (bias: Vec3) => void;
  reject: (err: ImuError) => void;
  timer: NodeJS.Timeout;
}

/** See the file header. */
export class CalibrationStage {
  private cal: DeviceCalibration = cloneCal(IDENTITY_CALIBRATION);
  private serial: string | null = null;
  private startup: StartupGyroBias | null;
  /** Reason of the last refused start-up window (logged once per reason). */
  private startupRefused: string | null = null;
  private request: BiasRequest | null = null;
  private magPoints: Float64Array | null = null;
  private magCount = 0;
  /** Live coverage and the point count it was computed for (a fit per status message would be wasted). */
  private coverage = { count: -1, value: 0 };
  private readonly out: ImuSample = { seq: 0, tUs: 0, t: 0, dt: 0, gyr: [0, 0, 0], acc: [0, 0, 0], mag: null, flags: 0 };

  constructor(
    private readonly store: CalibrationStore | null,
    private readonly log: (level: LogLevel, message: string, code?: ImuErrorCode) => void,
    /** Measure the gyro bias at start-up. Default true. */
    startupBias = true,
  ) {
    this.startup = startupBias ? new StartupGyroBias() : null;
  }

  /** The device (USB serial, if known) whose calibration applies; loads it from the store. */
  setDevice(serial: string | undefined): void {
    const s = serial ?? null;
    if (s === this.serial) return;
    this.serial = s;
    const stored = s !== null && this.store !== null ? this.store.get(s) : null;
    this.cal = cloneCal(stored ?? IDENTITY_CALIBRATION);
    if (stored) this.log('info', `calibration of device ${s} loaded (${stored.updated})`);
  }

  /** Hot path: updates the running estimators with the raw sample and returns it calibrated (a reused object). */
  apply(s: ImuSample): ImuSample {
    if (this.startup !== null) this.feedStartup(s);
    if (this.request !== null) this.feedRequest(s);
    if (this.magPoints !== null && s.mag !== null && this.magCount < MAX_MAG_POINTS) {
      this.magPoints.set(s.mag, 3 * this.magCount++);
    }
    return applyCalibration(s, this.cal, this.out);
  }

  /** Measures the bias over `seconds` of stillness; rejects with IMU_ERR_CALIBRATION on motion or no data. */
  estimateBias(seconds: number): Promise<Vec3> {
    if (this.request !== null) return Promise.reject(new ImuError('IMU_ERR_CALIBRATION', 'a bias estimate is already running'));
    return new Promise((resolve, reject) => {
      const timer = setTimeout(() => {
        this.request = null;
        reject(new ImuError('IMU_ERR_CALIBRATION', `estimateBias: no samples for ${seconds * 2 + 2} s`));
      }, (seconds * 2 + 2) * 1000);
      this.request = { est: new StartupGyroBias({ windowS: seconds }), resolve, reject, timer };
    });
  }

  /** Starts collecting magnetometer samples (rotate the device through all directions). */
  magCalStart(): { collecting: true } {
    this.magPoints = new Float64Array(3 * MAX_MAG_POINTS);
    this.magCount = 0;
    this.coverage = { count: -1, value: 0 };
    this.log('info', 'magnetometer calibration: rotate the device slowly through all directions');
    return { collecting: true };
  }

  /** Fits the ellipsoid to the collected points and applies (and stores) it; IMU_ERR_CALIBRATION if it cannot. */
  magCalStop(): MagCalResult {
    const pts = this.magPoints;
    if (pts === null) throw new ImuError('IMU_ERR_CALIBRATION', 'mag_cal_stop: no magnetometer calibration is running');
    this.magPoints = null;
    const fit = fitEllipsoid(pts.subarray(0, 3 * this.magCount));
    this.cal.magOffset = [...fit.offset];
    this.cal.magSoftIron = fit.softIron.map((r) => [...r]);
    this.cal.fitQuality = { ...this.cal.fitQuality, magResidualRms: fit.residualRms, magCoverage: fit.coverage, magFieldStrength: fit.fieldStrength };
    const stored = this.persist();
    return { ...fit, points: this.magCount, stored };
  }

  /** For the status message. */
  status(): CalibrationStatus {
    return {
      serial: this.serial,
      gyroBias: [...this.cal.gyroBias],
      magOffset: [...this.cal.magOffset],
      magSoftIron: this.cal.magSoftIron.map((r) => [...r]),
      // A refused window (no plausible bias) shows as moving; the log line says why.
      startupBias: startupStatus(this.startup),
      magCalPoints: this.magPoints !== null ? this.magCount : null,
      magCalCoverage: this.magPoints !== null ? this.liveCoverage(this.magPoints) : null,
      // The identity's epoch date is a placeholder, not a time anything was calibrated.
      updated: this.cal.updated === IDENTITY_CALIBRATION.updated ? null : this.cal.updated,
    };
  }

  /** Stops timers and rejects a pending request. */
  close(): void {
    if (this.request !== null) {
      clearTimeout(this.request.timer);
      this.request.reject(new ImuError('IMU_ERR_CALIBRATION', 'estimateBias: the bridge stopped'));
      this.request = null;
    }
  }

  /**
   * Coverage of the points so far. ellipsoid-fit.ts exports its direction binning only through
   * fitEllipsoid, so this fits; a fit refused for low coverage still reports it, one refused for
   * too few or degenerate points counts as 0.
   */
  private liveCoverage(pts: Float64Array): number {
    if (this.coverage.count !== this.magCount) {
      let value = 0;
      if (this.magCount >= MIN_ELLIPSOID_POINTS) {
        try {
          value = fitEllipsoid(pts.subarray(0, 3 * this.magCount)).coverage;
        } catch (err) {
          const c = err instanceof ImuError ? err.details?.coverage : undefined;
          value = typeof c === 'number' ? c : 0;
        }
      }
      this.coverage = { count: this.magCount, value };
    }
    return this.coverage.value;
  }

  private feedStartup(s: ImuSample): void {
    const st = this.startup!.update(s.gyr, s.acc, s.dt, s.mag, isGyroClipped(s));
    if (st === 'refused') {
      // Said once per reason until a bias is taken: a steady rotation would refuse every window.
      const r = this.startup!.getRefusal()!;
      if (r.reason !== this.startupRefused) this.log('warn', `start-up gyro bias not taken: ${r.message}; the previous bias stays`, 'IMU_ERR_BIAS_IMPLAUSIBLE');
      this.startupRefused = r.reason;
      return;
    }
    if (st !== 'done') return;
    this.startupRefused = null;
    const bias = this.startup!.getBias()!;
    this.startup = null;
    this.setBias(bias);
    this.log('info', `start-up gyro bias ${fmt(bias)} rad/s`);
  }

  private feedRequest(s: ImuSample): void {
    const r = this.request!;
    const st = r.est.update(s.gyr, s.acc, s.dt, s.mag, isGyroClipped(s));
    if (st === 'collecting') return;
    clearTimeout(r.timer);
    this.request = null;
    if (st === 'moving') {
      r.reject(new ImuError('IMU_ERR_CALIBRATION', 'estimateBias: motion seen, hold the device still and try again'));
      return;
    }
    if (st === 'refused') {
      const why = r.est.getRefusal()!;
      const err = new ImuError('IMU_ERR_BIAS_IMPLAUSIBLE', `estimateBias: ${why.message}; the previous bias stays`, { reason: why.reason, rate: why.rate });
      this.log('warn', err.message, err.code);
      r.reject(err);
      return;
    }
    const bias = r.est.getBias()!;
    this.setBias(bias);
    r.resolve(bias);
  }

  private setBias(bias: Vec3): void {
    this.cal.gyroBias = [bias[0], bias[1], bias[2]];
    this.persist();
  }

  private persist(): boolean {
    this.cal.updated = new Date().toISOString();
    if (this.serial === null || this.store === null) return false;
    try {
      this.store.save(this.serial, this.cal);
      return true;
    } catch (err) {
      const e = err as ImuError;
      this.log('error', `calibration not stored: ${e.message}`, e.code);
      return false;
    }
  }
}

function startupStatus(est: StartupGyroBias | null): CalibrationStatus['startupBias'] {
  if (est === null) return 'off';
  const st = est.getStatus();
  return st === 'refused' ? 'moving' : st;
}

function isGyroClipped(s: ImuSample): boolean {
  return s.clip !== undefined && (s.clip & CLIP_GYR) !== 0;
}

function cloneCal(c: Readonly<DeviceCalibration>): DeviceCalibration {
  return JSON.parse(JSON.stringify(c)) as DeviceCalibration;
}

function fmt(v: Vec3): string {
  return `[${v.map((x) => x.toFixed(5)).join(', ')}]`;
}
