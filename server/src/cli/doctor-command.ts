/** `imu-bridge doctor`: checks a board on the desk (port, firmware, link, sensors in a few poses) and reports. */
import type { Command } from 'commander';
import { ImuError } from '../errors.js';
import { runDoctor } from '../doctor/doctor-runner.js';
import { doctorJson, formatDoctorReport } from '../doctor/doctor-report.js';
import { numberOption, type CliIo } from './cli-io.js';

/** Adds `doctor` to `program`. */
export function registerDoctorCommand(program: Command, io: CliIo): void {
  program
    .command('doctor')
    .description(
      'check a board on the desk: finds the port (and says what to do about permissions), identifies the firmware, measures rate, loss, I2C and link errors, ' +
        'then guides you through a few poses (flat, on its side, on its end, a turn) to check gravity on each axis, gyro bias, the magnetic field and the axes\' signs. ' +
        'Exit code 1 when a check fails.',
    )
    .option('--port <path>', 'serial port (default: the first Teensy, USB 16c0:0483)')
    .option('--seconds <s>', 'length of the link measurement, s', '5')
    .option('--no-poses', 'skip the guided poses (also skipped when stdin is not a terminal)')
    .option('--pose-timeout <s>', 'how long each pose waits for the board to be still, s', '60')
    .option('--json', 'print the report as JSON on stdout (prompts stay on stderr)')
    .action(async (o: { port?: string; seconds: string; poses: boolean; poseTimeout: string; json?: boolean }) => {
      const seconds = numberOption('seconds', o.seconds, 0.5, 600);
      const poseTimeoutS = numberOption('pose-timeout', o.poseTimeout, 1, 3600);
      const report = await runDoctor(
        { say: (t) => io.err(t), ...(io.keys !== undefined ? { keys: io.keys } : {}) },
        { ...(o.port !== undefined ? { port: o.port } : {}), seconds, poses: o.poses, poseTimeoutS },
      );
      io.out(o.json === true ? doctorJson(report) : formatDoctorReport(report));
      const failed = report.checks.filter((c) => c.status === 'fail');
      if (failed.length > 0) {
        throw new ImuError('IMU_ERR_DOCTOR', `${failed.length} check${failed.length > 1 ? 's' : ''} failed: ${failed.map((c) => c.id).join(', ')}`, { failed: failed.map((c) => c.id) });
      }
    });
}
