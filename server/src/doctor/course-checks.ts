/**
 * Sensor checks on a course board (text stream): what its own lines say. The IMU homework's
 * firmware prints, in stream mode 0 INFO, its read rate (`nReads/sec`), the gyro bias it measured
 * (`GYR_BIAS`, °/s) and the mean accelerometer reading while measuring it (`ACC_BIAS`, m/s²);
 * raw samples with sequence numbers, timestamps and a magnetometer it does not send, so loss,
 * I2C errors, the field and the pose checks cannot be made.
 */
import type { CourseBoardStatus } from '../pipeline/course-board-control.js';
import { STANDARD_GRAVITY } from '../protocol/unit-converter.js';
import { result, type CheckResult, type CheckStatus } from './check-result.js';
import { DEFAULT_POSE_THRESHOLDS, type PoseThresholds } from './pose-checks.js';

/** Checks of a course board from its status after the measurement; `lines` text records in `seconds`. */
export function courseSensorChecks(c: CourseBoardStatus, lines: number, seconds: number, th: PoseThresholds = DEFAULT_POSE_THRESHOLDS): CheckResult[] {
  const out: CheckResult[] = [];
  const lineRate = seconds > 0 ? lines / seconds : 0;
  if (c.reads_per_sec !== null) {
    const r = c.reads_per_sec;
    out.push(result('rate', 'sample rate', r > 0 ? 'pass' : 'fail', `the board reads the IMU ${r} times a second (its nReads/sec line); ${lineRate.toFixed(0)} lines/s arrive`, r, r > 0 ? undefined : 'the board reads nothing from the IMU: check its wiring'));
  } else {
    out.push(result('rate', 'sample rate', lines > 0 ? 'pass' : 'fail', `${lineRate.toFixed(0)} lines/s (mode ${c.mode_name ?? '?'}; the read rate is printed in mode 0 INFO only)`, lineRate, lines > 0 ? undefined : 'no lines from the board: press its reset button'));
  }
  if (c.gyr_bias !== null) {
    const worst = Math.max(...c.gyr_bias.map(Math.abs));
    const status: CheckStatus = worst <= th.biasPass ? 'pass' : worst <= th.biasWarn ? 'warn' : 'fail';
    out.push(
      result('gyro-bias', 'gyro bias at rest', status, `${c.gyr_bias.map((b) => b.toFixed(2)).join(', ')} °/s (the board's GYR_BIAS line)`, c.gyr_bias, status === 'pass' ? undefined : "keep the board still while it measures the bias (after reset, or send 'b')"),
    );
  } else {
    out.push(result('gyro-bias', 'gyro bias at rest', 'skip', 'no GYR_BIAS line (printed in mode 0 INFO)', null));
  }
  if (c.acc_bias !== null) {
    const norm = Math.hypot(...c.acc_bias);
    const err = Math.abs(norm - STANDARD_GRAVITY);
    const status: CheckStatus = err <= th.gravityPass ? 'pass' : err <= th.gravityWarn ? 'warn' : 'fail';
    out.push(result('gravity', 'gravity at rest', status, `|g| ${norm.toFixed(2)} m/s² (the board's ACC_BIAS line)`, norm, status === 'pass' ? undefined : 'the accelerometer reads far from 1 g: the board was moving while it measured, or a wrong scale'));
  }
  const why = 'the course firmware sends no raw samples, sequence numbers or magnetometer readings; flash firmware/imu_teensy for these checks';
  out.push(result('loss', 'lost samples', 'skip', 'not measurable on a text stream', null, why));
  out.push(result('mag-field', 'magnetic field', 'skip', 'the course firmware reads no magnetometer', null, why));
  out.push(result('poses', 'guided poses', 'skip', 'not run on a course board', null, why));
  return out;
}
