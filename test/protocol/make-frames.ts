/** Frame factories shared by the protocol tests. */
import type { InfoFrame, SampleFrame } from '../../server/src/protocol/frames.js';
import { STATUS_IMU_OK, STATUS_MAG_16BIT, STATUS_MAG_PRESENT, STATUS_STREAMING } from '../../server/src/protocol/frames.js';

/** An info frame of the firmware's default configuration, with overrides. */
export function makeInfo(over: Partial<InfoFrame> = {}): InfoFrame {
  return {
    kind: 'info',
    protocol: 1,
    fw: [0, 1, 0],
    whoAmI: 0x71,
    magWia: 0x48,
    status: STATUS_STREAMING | STATUS_MAG_PRESENT | STATUS_IMU_OK | STATUS_MAG_16BIT,
    gyroFsDps: 2000,
    accelFsG: 4,
    dlpfCfg: 1,
    rateHz: 1000,
    magRateHz: 100,
    asa: [128, 128, 128],
    overruns: 0,
    i2cErrors: 0,
    ...over,
  };
}

/** A sample frame with distinct counts derived from `seq`, with overrides. */
export function makeSample(seq: number, over: Partial<SampleFrame> = {}): SampleFrame {
  const s = seq & 0xffff;
  return {
    kind: 'sample',
    flags: 1,
    seq: s,
    tUs: (seq * 1000) >>> 0,
    acc: [(s % 30000) - 15000, 8192, -1],
    gyr: [16, -16, (s * 7) & 0x7fff],
    mag: [100, -200, 300],
    ...over,
  };
}
