/**
 * Per-user calibration file, keyed by the device's USB serial number:
 * `$IMU_BRIDGE_CONFIG_DIR/calibration.json`, else `$XDG_CONFIG_HOME/imu-bridge/`, else
 * `~/.config/imu-bridge/`. Written atomically (temp file + rename); a missing file is empty and a
 * corrupt one is reported (not thrown) so the bridge runs uncalibrated instead of crashing.
 */
import { readFileSync, renameSync, writeFileSync, unlinkSync } from 'node:fs';
import { homedir } from 'node:os';
import { dirname, join } from 'node:path';
import { makeDirectory } from '../make-dir.js';
import { ImuError } from '../errors.js';
import { validateCalibration, type DeviceCalibration } from './calibration.js';

/** File format version written in the file. */
const FILE_VERSION = 1;
const FILE_NAME = 'calibration.json';

/** Options of {@link CalibrationStore}. */
export interface CalibrationStoreOptions {
  /** Directory of `calibration.json`; default from the environment as described above. */
  dir?: string;
  /** Environment to read the directory variables from; default `process.env`. */
  env?: NodeJS.ProcessEnv;
}

/** What {@link CalibrationStore.load} found. */
export interface CalibrationLoadResult {
  /** Valid calibrations by serial number (a Map: a serial such as `__proto__` is data, not a key of an object). */
  devices: Map<string, DeviceCalibration>;
  /** Why the file (or an entry of it) could not be used; undefined when all is well or the file is missing. */
  error?: ImuError;
}

/** The config directory: `IMU_BRIDGE_CONFIG_DIR`, else `$XDG_CONFIG_HOME/imu-bridge`, else `~/.config/imu-bridge`. */
export function defaultConfigDir(env: NodeJS.ProcessEnv = process.env): string {
  if (env.IMU_BRIDGE_CONFIG_DIR) return env.IMU_BRIDGE_CONFIG_DIR;
  if (env.XDG_CONFIG_HOME) return join(env.XDG_CONFIG_HOME, 'imu-bridge');
  return join(homedir(), '.config', 'imu-bridge');
}

/** Reads and writes the calibration file. */
export class CalibrationStore {
  /** Full path of the calibration file. */
  readonly path: string;
  private devices = new Map<string, DeviceCalibration>();

  constructor(options: CalibrationStoreOptions = {}) {
    this.path = join(options.dir ?? defaultConfigDir(options.env), FILE_NAME);
  }

  /** Reads the file; a missing file gives no devices, a corrupt file or entry is reported in `error` and skipped. */
  load(): CalibrationLoadResult {
    this.devices = new Map();
    let text: string;
    try {
      text = readFileSync(this.path, 'utf8');
    } catch (err) {
      if ((err as NodeJS.ErrnoException).code === 'ENOENT') return { devices: new Map() };
      return { devices: new Map(), error: new ImuError('IMU_ERR_FILE', `cannot read ${this.path}: ${(err as Error).message}`, { path: this.path }) };
    }
    let parsed: unknown;
    try {
      parsed = JSON.parse(text);
    } catch (err) {
      return { devices: new Map(), error: new ImuError('IMU_ERR_CALIBRATION', `${this.path} is not valid JSON (${(err as Error).message}); ignoring it`, { path: this.path }) };
    }
    const root = parsed as { version?: unknown; devices?: unknown };
    if (typeof parsed !== 'object' || parsed === null || typeof root.devices !== 'object' || root.devices === null || Array.isArray(root.devices)) {
      return { devices: new Map(), error: new ImuError('IMU_ERR_CALIBRATION', `${this.path}: expected { "version": ${FILE_VERSION}, "devices": { serial: calibration } }; ignoring it`, { path: this.path }) };
    }
    const bad: string[] = [];
    let firstError: ImuError | undefined;
    for (const [serial, entry] of Object.entries(root.devices as Record<string, unknown>)) {
      try {
        this.devices.set(serial, validateCalibration(entry, `${this.path} device '${serial}'`));
      } catch (err) {
        bad.push(serial);
        firstError ??= err as ImuError;
      }
    }
    const result: CalibrationLoadResult = { devices: new Map(this.devices) };
    if (firstError !== undefined) {
      result.error = new ImuError('IMU_ERR_CALIBRATION', `${firstError.message} (skipped devices: ${bad.join(', ')})`, { path: this.path, skipped: bad });
    }
    return result;
  }

  /** The calibration of the device with USB serial `serial`, or null (after {@link load} or {@link save}). */
  get(serial: string): DeviceCalibration | null {
    return this.devices.get(serial) ?? null;
  }

  /** Validates `cal`, stores it for `serial` and rewrites the file atomically; throws `IMU_ERR_CALIBRATION` or `IMU_ERR_FILE`. */
  save(serial: string, cal: DeviceCalibration): void {
    if (typeof serial !== 'string' || serial.length === 0) throw new ImuError('IMU_ERR_CALIBRATION', 'calibration needs a device serial number');
    this.devices.set(serial, validateCalibration(cal));
    const dir = dirname(this.path);
    const tmp = `${this.path}.${process.pid}.tmp`;
    try {
      makeDirectory(dir);
      writeFileSync(tmp, `${JSON.stringify({ version: FILE_VERSION, devices: Object.fromEntries(this.devices) }, null, 2)}\n`, { mode: 0o644 });
      renameSync(tmp, this.path);
    } catch (err) {
      try {
        unlinkSync(tmp);
      } catch {
        // the temp file was never created
      }
      throw new ImuError('IMU_ERR_FILE', `cannot write ${this.path}: ${(err as Error).message}`, { path: this.path });
    }
  }
}
