/**
 * The course firmware's text lines (../shared/course-lab-stream.md) made from our estimates, in
 * its units, frames and number format (docs/course.md): quaternions sensor → course world (y up)
 * `w x y z` to 3 decimals, angles in degrees to 3 decimals, rates deg/s, accelerations m/s².
 */
import { enuToCourse } from '../protocol/text-stream-parser.js';
import type { Quat } from '../math/quat.js';
import type { Vec3 } from '../math/vec3.js';
import type { FlatAngles } from '../contract/ws-messages.js';

const DEG = 180 / Math.PI;

/** `printf("%.Nf", x)` as the Teensy prints it (`-0.000` for small negatives, `nan`, `inf`). */
export function courseFixed(x: number, digits = 3): string {
  if (Number.isNaN(x)) return 'nan';
  if (!Number.isFinite(x)) return x > 0 ? 'inf' : '-inf';
  return (x < 0 || Object.is(x, -0) ? '-' : '') + Math.abs(x).toFixed(digits);
}

const scratch: Quat = [1, 0, 0, 0];

/** `QC`/`QG w x y z` of an orientation already in the course frame. */
export function courseQuatLine(tag: 'QC' | 'QG', qCourse: Readonly<Quat>): string {
  return `${tag} ${courseFixed(qCourse[0])} ${courseFixed(qCourse[1])} ${courseFixed(qCourse[2])} ${courseFixed(qCourse[3])}`;
}

/** `QC w x y z` of our ENU sensor-to-earth quaternion, converted to the course frame. */
export function courseQcLine(qEnu: Readonly<Quat>): string {
  return courseQuatLine('QC', enuToCourse(qEnu, scratch));
}

/**
 * The course's accelerometer tilt, degrees: `[pitch, yaw, roll]` with yaw 0, from
 * a = g·(cos p·sin r, cos p·cos r, −sin p) (R = Rz(−r)·Rx(−p)·Ry(−y) takes gravity into the sensor
 * frame): pitch = −atan2(a_z, sign(a_y)·√(a_x² + a_y²)), roll = atan2(a_x, a_y).
 */
export function courseTiltDeg(acc: Readonly<Vec3>, out: Vec3 = [0, 0, 0]): Vec3 {
  const [ax, ay, az] = acc;
  out[0] = -Math.atan2(az, (ay >= 0 ? 1 : -1) * Math.hypot(ax, ay)) * DEG;
  out[1] = 0;
  out[2] = Math.atan2(ax, ay) * DEG;
  return out;
}

const tilt: Vec3 = [0, 0, 0];

/** `EA pitch yaw roll` from a specific force (m/s², sensor frame). */
export function courseEaLine(acc: Readonly<Vec3>): string {
  courseTiltDeg(acc, tilt);
  return `EA ${courseFixed(tilt[0])} ${courseFixed(tilt[1])} ${courseFixed(tilt[2])}`;
}

/** `FLAT gyr acc comp`, degrees. */
export function courseFlatLine(flat: FlatAngles): string {
  return `FLAT ${courseFixed(flat.gyrDeg)} ${courseFixed(flat.accDeg)} ${courseFixed(flat.compDeg)}`;
}

/** `GYR: x y z`, deg/s, from a bias-free rate in rad/s. */
export function courseGyrLine(rate: Readonly<Vec3>): string {
  return `GYR: ${courseFixed(rate[0] * DEG)} ${courseFixed(rate[1] * DEG)} ${courseFixed(rate[2] * DEG)}`;
}

/** `ACC: x y z`, m/s². */
export function courseAccLine(acc: Readonly<Vec3>): string {
  return `ACC: ${courseFixed(acc[0])} ${courseFixed(acc[1])} ${courseFixed(acc[2])}`;
}
