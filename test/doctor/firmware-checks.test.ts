/** Firmware identification from the info frame, an unknown protocol, a course board, or silence. */
import { describe, expect, it } from 'vitest';
import { firmwareChecks, type FirmwareEvidence } from '../../server/src/doctor/firmware-checks.js';
import { STATUS_IMU_OK, STATUS_INT_POLLING, STATUS_MAG_16BIT, STATUS_MAG_PRESENT, STATUS_STREAMING, type InfoFrame } from '../../server/src/protocol/frames.js';
import type { CourseBoardStatus } from '../../server/src/pipeline/course-board-control.js';

const INFO: InfoFrame = {
  kind: 'info',
  protocol: 1,
  fw: [0, 2, 0],
  whoAmI: 0x71,
  magWia: 0x48,
  status: STATUS_STREAMING | STATUS_MAG_PRESENT | STATUS_IMU_OK | STATUS_MAG_16BIT,
  gyroFsDps: 2000,
  accelFsG: 16,
  dlpfCfg: 1,
  rateHz: 1000,
  magRateHz: 100,
  asa: [176, 178, 165],
  overruns: 0,
  i2cErrors: 0,
};
const ev = (over: Partial<FirmwareEvidence>): FirmwareEvidence => ({ stream: 'binary', info: null, unsupported: null, course: null, bytes: 1000, logs: [], ...over });
const byId = (e: FirmwareEvidence) => new Map(firmwareChecks(e).map((c) => [c.id, c]));

describe('firmwareChecks', () => {
  it('identifies our firmware and a healthy MPU-9250', () => {
    const c = byId(ev({ info: INFO }));
    expect(c.get('firmware')!.figure).toMatch(/^imu_teensy 0\.2\.0, protocol 1/);
    expect(c.get('imu-setup')).toMatchObject({ status: 'pass', figure: 'MPU-9250, WHO_AM_I 0x71' });
    expect(c.get('magnetometer')!.status).toBe('pass');
    expect(c.get('int-pin')!.status).toBe('pass');
    expect(c.get('config')!.figure).toBe('1000 Hz, ±16 g, ±2000 °/s, DLPF 1, streaming');
  });

  it('warns an MPU-6500 die (no magnetometer) and INT polling', () => {
    const c = byId(ev({ info: { ...INFO, whoAmI: 0x70, magWia: 0, status: STATUS_STREAMING | STATUS_IMU_OK | STATUS_INT_POLLING } }));
    expect(c.get('magnetometer')!.status).toBe('warn');
    expect(c.get('magnetometer')!.figure).toContain('MPU-6500');
    expect(c.get('int-pin')!.status).toBe('warn');
    expect(c.get('int-pin')!.advice).toContain('pin 2');
  });

  it('fails a set-up that does not finish, naming the state and what to check', () => {
    const c = byId(ev({ info: { ...INFO, status: 2 << 5 } }));
    expect(c.get('imu-setup')).toMatchObject({ status: 'fail', value: 'NO_MPU' });
    expect(c.get('imu-setup')!.advice).toContain('AD0 to GND');
  });

  it('fails an unknown protocol version and a silent or foreign port', () => {
    expect(firmwareChecks(ev({ unsupported: { kind: 'info_unknown', protocol: 9, fw: [3, 0, 0], length: 30 } }))[0]).toMatchObject({ status: 'fail', value: 'protocol 9' });
    expect(firmwareChecks(ev({ stream: null, bytes: 0 }))[0].figure).toBe('nothing: no byte came from the port');
    expect(firmwareChecks(ev({ stream: null, bytes: 300 }))[0].figure).toContain('neither our protocol');
    expect(firmwareChecks(ev({ stream: 'binary' }))[0].status).toBe('fail');
    const refused = firmwareChecks(ev({ stream: 'binary', logs: ['info frame refused: rateHz 7000 Hz is not an MPU-9250 rate; samples wait for a valid one'] }))[0];
    expect(refused.status).toBe('fail');
    expect(refused.figure).toContain('impossible for an MPU-9250: info frame refused: rateHz 7000');
  });

  it('names a course board and what its firmware can do', () => {
    const course = { firmware: 'orientation', about: 'course IMU firmware: …', mode: 2, mode_name: 'THREED', auto_selects: 1 } as CourseBoardStatus;
    const [c] = firmwareChecks(ev({ stream: 'text', course }));
    expect(c.status).toBe('pass');
    expect(c.figure).toContain('course IMU firmware (text stream), stream mode 2 THREED');
    expect(c.advice).toContain('flash firmware/imu_teensy');
  });
});
