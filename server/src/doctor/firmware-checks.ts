/**
 * What runs on the board, from what it sends: our protocol's info frame (firmware and protocol
 * version, chip ids, set-up state, INT polling, ranges and rate), an info frame of a protocol
 * version this bridge does not know, a course firmware's text stream (which firmware, its mode,
 * read rate and bias lines), or nothing recognisable.
 */
import {
  infoIntPolling,
  infoSetupState,
  SETUP_BUS_STUCK,
  SETUP_DONE,
  SETUP_ERROR,
  SETUP_NO_MPU,
  SETUP_STATE_NAMES,
  SETUP_WRONG_CHIP,
  STATUS_IMU_OK,
  STATUS_MAG_16BIT,
  STATUS_MAG_PRESENT,
  STATUS_STREAMING,
  SUPPORTED_PROTOCOLS,
  type InfoFrame,
  type UnknownInfoFrame,
} from '../protocol/frames.js';
import type { CourseBoardStatus } from '../pipeline/course-board-control.js';
import { result, type CheckResult } from './check-result.js';

/** What came from the board during the wait for its first words. */
export interface FirmwareEvidence {
  /** What the port speaks, null when nothing was recognised. */
  stream: 'binary' | 'text' | null;
  /** The latest info frame of a known protocol version. */
  info: InfoFrame | null;
  /** An info frame of an unknown protocol version. */
  unsupported: UnknownInfoFrame | null;
  /** The course board's state (text streams). */
  course: CourseBoardStatus | null;
  /** Bytes received. */
  bytes: number;
  /** Device log frames received (text). */
  logs: readonly string[];
}

const CHIP_NAMES: Record<number, string> = { 0x71: 'MPU-9250', 0x73: 'MPU-9255', 0x70: 'MPU-6500 (no magnetometer)' };

/** What each set-up state means on the bench (firmware/README.md, LED table). */
const SETUP_ADVICE: Record<number, string> = {
  [SETUP_BUS_STUCK]: 'SDA or SCL stays low after the bus clear: check SDA (pin 18) / SCL (pin 19) for a short or swapped wire; power-cycle the MPU board',
  [SETUP_NO_MPU]: 'nothing answers at I2C 0x68: check VCC (3.3 V), GND, SDA/SCL, AD0 to GND, pull-ups on SDA/SCL',
  [SETUP_WRONG_CHIP]: 'WHO_AM_I is not 0x70/0x71/0x73: a different chip (e.g. 0x68, an MPU-6050) is not supported',
  [SETUP_ERROR]: 'a transfer failed or a register read back wrong: loose wire or noise; shorten the wires, check the pull-ups',
};

const hex = (v: number): string => `0x${v.toString(16).padStart(2, '0')}`;

/** The checks of the board's identity and set-up. */
export function firmwareChecks(e: FirmwareEvidence): CheckResult[] {
  if (e.unsupported !== null) {
    const u = e.unsupported;
    return [
      result(
        'firmware',
        'firmware',
        'fail',
        `our binary protocol, version ${u.protocol} (firmware ${u.fw.join('.')}); this imu-bridge knows ${SUPPORTED_PROTOCOLS.join(', ')}`,
        `protocol ${u.protocol}`,
        'update imu-bridge, or flash the firmware of this imu-bridge (firmware/README.md)',
      ),
    ];
  }
  if (e.info !== null) return infoChecks(e.info);
  if (e.stream === 'text' && e.course !== null) return courseChecks(e.course);
  const refused = e.logs.find((l) => l.startsWith('info frame refused'));
  if (e.stream === 'binary' && refused !== undefined) {
    return [result('firmware', 'firmware', 'fail', `our binary protocol, but its info frame is impossible for an MPU-9250: ${refused}`, null, 'a corrupted or foreign firmware speaking our framing: flash firmware/imu_teensy again')];
  }
  if (e.stream === 'binary') {
    return [
      result('firmware', 'firmware', 'fail', 'our binary protocol, but no info frame came (REQUEST_INFO unanswered, no periodic one)', null, 'reset the Teensy (button or replug); if it persists flash firmware/imu_teensy again'),
    ];
  }
  const what = e.bytes === 0 ? 'nothing: no byte came from the port' : `${e.bytes} bytes, neither our protocol nor a course firmware's text stream`;
  return [
    result(
      'firmware',
      'firmware',
      'fail',
      what,
      null,
      e.bytes === 0
        ? 'is the Teensy flashed (firmware/README.md, "Flashing")? a Teensy without a sketch, or one stuck in the bootloader, sends nothing; press its button or flash it'
        : 'check that this is the Teensy (imu-bridge ports), that its USB Type is Serial, and that no other program talks to it; a serial monitor set to another baud rate does not matter (USB CDC)',
    ),
  ];
}

function infoChecks(info: InfoFrame): CheckResult[] {
  const out: CheckResult[] = [];
  const chip = CHIP_NAMES[info.whoAmI] ?? `unknown chip (WHO_AM_I ${hex(info.whoAmI)})`;
  out.push(
    result(
      'firmware',
      'firmware',
      'pass',
      `imu_teensy ${info.fw.join('.')}, protocol ${info.protocol}: raw accel/gyro/mag counts with timestamps, seq numbers and CRC; takes START, STOP, SET_RATE, SET_RANGES`,
      info.fw.join('.'),
    ),
  );
  const setup = infoSetupState(info);
  if (setup !== SETUP_DONE || (info.status & STATUS_IMU_OK) === 0) {
    const name = SETUP_STATE_NAMES[setup] ?? `state ${setup}`;
    out.push(result('imu-setup', 'IMU set-up', 'fail', `${name} (WHO_AM_I ${hex(info.whoAmI)}); the board retries with backoff`, name, SETUP_ADVICE[setup] ?? 'see the log frames above and firmware/README.md'));
  } else {
    out.push(result('imu-setup', 'IMU set-up', 'pass', `${chip}, WHO_AM_I ${hex(info.whoAmI)}`, chip));
  }
  if ((info.status & STATUS_MAG_PRESENT) !== 0) {
    out.push(result('magnetometer', 'magnetometer', 'pass', `AK8963 (WIA ${hex(info.magWia)}), ${(info.status & STATUS_MAG_16BIT) !== 0 ? '16' : '14'}-bit at ${info.magRateHz} Hz, ASA ${info.asa.join('/')}`, info.magRateHz));
  } else if (info.whoAmI === 0x70) {
    out.push(
      result(
        'magnetometer',
        'magnetometer',
        'warn',
        'none: WHO_AM_I 0x70 is an MPU-6500 die (sold on many "MPU-9250" boards), which has no AK8963',
        null,
        'accel and gyro work; without a magnetometer the heading drifts slowly. For a stable heading use a board with a real MPU-9250 (WHO_AM_I 0x71)',
      ),
    );
  } else if (setup === SETUP_DONE) {
    out.push(result('magnetometer', 'magnetometer', 'warn', `AK8963 not answering (WIA ${hex(info.magWia)})`, null, 'accel and gyro stream; the heading drifts. A damaged AK8963 or a board without one; check the board\'s markings'));
  }
  if (infoIntPolling(info)) {
    out.push(
      result(
        'int-pin',
        'data-ready (INT)',
        'warn',
        'no INT edge: the firmware polls INT_STATUS over I2C (timestamps jitter by up to a loop pass)',
        'polling',
        'wire MPU INT to Teensy pin 2 for exact timestamps (firmware/README.md, Wiring); or set mpuIntPin = -1 to poll on purpose',
      ),
    );
  } else if (setup === SETUP_DONE) {
    out.push(result('int-pin', 'data-ready (INT)', 'pass', 'INT edges on pin 2', 'edge'));
  }
  out.push(
    result(
      'config',
      'configuration',
      (info.status & STATUS_STREAMING) !== 0 ? 'pass' : 'warn',
      `${info.rateHz} Hz, ±${info.accelFsG} g, ±${info.gyroFsDps} °/s, DLPF ${info.dlpfCfg}${(info.status & STATUS_STREAMING) !== 0 ? ', streaming' : ', stopped'}`,
      [info.rateHz, info.accelFsG, info.gyroFsDps],
      (info.status & STATUS_STREAMING) !== 0 ? undefined : 'the board was stopped (STOP); the doctor sent START; the page starts it with its start button',
    ),
  );
  return out;
}

function courseChecks(c: CourseBoardStatus): CheckResult[] {
  const name = c.firmware === 'orientation' ? 'course IMU firmware (text stream)' : c.firmware === 'pose-tracking' ? 'course pose-tracking firmware (text stream)' : 'a course firmware (text stream)';
  const mode = c.mode_name !== null ? `, stream mode ${c.mode} ${c.mode_name}` : '';
  const selected = c.auto_selects > 0 ? `; imu-bridge sent '2' (THREED) as serve does` : '';
  return [
    result(
      'firmware',
      'firmware',
      'pass',
      `${name}${mode}${selected}. ${c.about}`,
      c.firmware,
      'for raw samples with timestamps, loss counters and the magnetometer, flash firmware/imu_teensy (firmware/README.md); the course firmware works with serve as it is',
    ),
  ];
}
