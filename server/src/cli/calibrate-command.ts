/** `imu-bridge calibrate mag|accel DUMP`: magnetometer ellipsoid / accelerometer six-position fits from a recording, optionally stored for a device. */
import { readFileSync } from 'node:fs';
import type { Command } from 'commander';
import { ImuError } from '../errors.js';
import { readDumpSamples } from '../protocol/dump-reader.js';
import { fitEllipsoid, type EllipsoidFit } from '../calibration/ellipsoid-fit.js';
import { CalibrationStore } from '../calibration/calibration-store.js';
import { IDENTITY_CALIBRATION, type DeviceCalibration } from '../calibration/calibration.js';
import type { CliIo } from './cli-io.js';
import { fitDumpAccelerometer } from './accel-dump-calibration.js';
import { checkInputFile } from './input-file-check.js';

/** Fits the magnetometer samples of a dump (µT, sensor frame). */
export function fitDumpMagnetometer(path: string): EllipsoidFit & { points: number } {
  checkInputFile(path, 'calibrate mag', ['dump'], 'dump');
  let buf: Buffer;
  try {
    buf = readFileSync(path);
  } catch (err) {
    throw new ImuError('IMU_ERR_FILE', `cannot read dump '${path}': ${(err as Error).message}`, { path });
  }
  const mags = readDumpSamples(buf).samples.filter((s) => s.mag !== null);
  const pts = new Float64Array(3 * mags.length);
  mags.forEach((s, i) => pts.set(s.mag!, 3 * i));
  return { ...fitEllipsoid(pts), points: mags.length };
}

/** Loads the store (a corrupt file is reported and ignored) and saves `change` over the device's calibration. */
function storeFor(io: CliIo, serial: string, configDir: string | undefined, change: (base: DeviceCalibration) => DeviceCalibration): void {
  const store = new CalibrationStore(configDir !== undefined ? { dir: configDir } : {});
  const loaded = store.load();
  if (loaded.error) io.err(`warning: ${loaded.error.code}: ${loaded.error.message}`);
  const base: DeviceCalibration = store.get(serial) ?? (JSON.parse(JSON.stringify(IDENTITY_CALIBRATION)) as DeviceCalibration);
  store.save(serial, { ...change(base), updated: new Date().toISOString() });
  io.out(`stored for device ${serial} in ${store.path}`);
}

/** Adds `calibrate` to `program`. */
export function registerCalibrateCommand(program: Command, io: CliIo): void {
  const cal = program.command('calibrate').description('sensor calibration from recordings');
  cal
    .command('mag')
    .description('magnetometer hard/soft-iron ellipsoid fit from a dump (rotate the device through all directions while recording)')
    .argument('<dump>', 'raw dump')
    .option('--serial <sn>', 'store the result for the device with this USB serial number')
    .option('--config-dir <dir>', 'calibration folder (default: $IMU_BRIDGE_CONFIG_DIR, $XDG_CONFIG_HOME/imu-bridge or ~/.config/imu-bridge)')
    .action((dump: string, o: { serial?: string; configDir?: string }) => {
      const fit = fitDumpMagnetometer(dump);
      const m = fit.softIron.map((r) => r.map((x) => x.toFixed(4).padStart(8)).join(' '));
      io.out(
        [
          `points:         ${fit.points}`,
          `offset (µT):    ${fit.offset.map((x) => x.toFixed(3)).join(', ')}`,
          `soft iron:      ${m[0]}`,
          `                ${m[1]}`,
          `                ${m[2]}`,
          `field (µT):     ${fit.fieldStrength.toFixed(2)}`,
          `residual (µT):  ${fit.residualRms.toFixed(3)} RMS`,
          `coverage:       ${(fit.coverage * 100).toFixed(0)} % of directions`,
        ].join('\n'),
      );
      if (o.serial === undefined) return;
      storeFor(io, o.serial, o.configDir, (base) => ({
        ...base,
        magOffset: [...fit.offset],
        magSoftIron: fit.softIron.map((r) => [...r]),
        fitQuality: { ...base.fitQuality, magResidualRms: fit.residualRms, magCoverage: fit.coverage, magFieldStrength: fit.fieldStrength },
      }));
    });
  cal
    .command('accel')
    .description('six-position accelerometer offset and scale from a dump (hold the board still with each of ±x, ±y, ±z up for a few seconds)')
    .argument('<dump>', 'raw dump')
    .option('--serial <sn>', 'store the result for the device with this USB serial number')
    .option('--config-dir <dir>', 'calibration folder (default: $IMU_BRIDGE_CONFIG_DIR, $XDG_CONFIG_HOME/imu-bridge or ~/.config/imu-bridge)')
    .action((dump: string, o: { serial?: string; configDir?: string }) => {
      const fit = fitDumpAccelerometer(dump);
      io.out(
        [
          `samples:         ${fit.samples}`,
          `still windows:   ${['+x', '-x', '+y', '-y', '+z', '-z'].map((n, i) => `${n} ${fit.windows[i]}`).join(', ')}`,
          `offset (m/s²):   ${fit.offset.map((x) => x.toFixed(4)).join(', ')}`,
          `scale:           ${fit.scale.map((x) => x.toFixed(5)).join(', ')}`,
          `residual (m/s²): ${fit.residualRms.toFixed(4)} RMS`,
        ].join('\n'),
      );
      if (o.serial === undefined) return;
      storeFor(io, o.serial, o.configDir, (base) => ({
        ...base,
        accOffset: [...fit.offset],
        accScale: [...fit.scale],
        fitQuality: { ...base.fitQuality, accResidualRms: fit.residualRms },
      }));
    });
}
