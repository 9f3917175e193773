/**
 * Each bench fault of issue 8, injected into the virtual Teensy and seen at the serial port: what
 * the firmware reports (log frames, info status, seq gaps with OVERRUN) and that it keeps
 * streaming. The boards run concurrently; each test asks for the info (REQUEST_INFO) as a host
 * that opens the port after boot does, since frames sent before the port was open are gone.
 */
import { describe, expect, it } from 'vitest';
import {
  CMD_REQUEST_INFO,
  FLAG_MAG_NEW,
  FLAG_OVERRUN,
  SETUP_BUS_STUCK,
  STATUS_IMU_OK,
  STATUS_MAG_PRESENT,
  infoIntPolling,
  infoSetupState,
  type DeviceFrame,
  type InfoFrame,
  type SampleFrame,
} from '../../server/src/protocol/frames.js';
import { openVirtualTeensy } from '../helpers/virtual-teensy.js';
import { isAck, isInfo, isLog, openFrameReader, type FrameReader } from '../helpers/serial-frames.js';

/** Asks for the info; resolves with the log texts and the info frame that answer. */
async function askInfo(c: FrameReader): Promise<{ logs: string[]; info: InfoFrame; at: number }> {
  const from = c.frames.length;
  c.send({ kind: 'request_info' });
  const [, ackAt] = await c.waitFor(isAck(CMD_REQUEST_INFO), from);
  const [info, at] = await c.waitFor(isInfo, ackAt);
  const logs = c.frames.slice(from, at).filter(isLog).map((l) => `${l.level} ${l.text}`);
  return { logs, info, at };
}

/**
 * The first sample after `from` whose seq jumps by at least `minGap` from its predecessor's. (A
 * loaded host can also cost the virtual board a sample or two now and then; those gaps are
 * smaller than the faults'.)
 */
async function firstGap(c: FrameReader, from: number, minGap: number, timeoutMs = 8000): Promise<{ sample: SampleFrame; gap: number }> {
  const deadline = Date.now() + timeoutMs;
  for (;;) {
    const s = c.frames.slice(from).filter((f: DeviceFrame): f is SampleFrame => f.kind === 'sample');
    for (let i = 1; i < s.length; i++) {
      const gap = (s[i].seq - s[i - 1].seq + 65536) % 65536;
      if (gap >= minGap) return { sample: s[i], gap };
    }
    if (Date.now() > deadline) throw new Error(`no seq gap in ${s.length} samples`);
    await new Promise((r) => setTimeout(r, 20));
  }
}

describe('virtual Teensy faults, seen at the port', () => {
  it('bus held low at boot: cleared before Wire.begin, streams, says so', async () => {
    const c = await openFrameReader((await openVirtualTeensy({ faults: ['bus-stuck=5'] })).path);
    const { logs, info, at } = await askInfo(c);
    expect(logs).toContain('1 I2C bus clear: SDA held low, freed after 5 SCL pulses');
    expect(info.status & STATUS_IMU_OK).toBe(STATUS_IMU_OK);
    await c.samples(at, 50);
  });

  it('bus held low for 3 s: BUS_STUCK while it retries, then streams', async () => {
    const c = await openFrameReader((await openVirtualTeensy({ faults: ['bus-stuck-for=3'] })).path);
    const first = await askInfo(c);
    expect(infoSetupState(first.info)).toBe(SETUP_BUS_STUCK);
    expect(first.info.status & STATUS_IMU_OK).toBe(0);
    expect(first.logs.some((l) => l.startsWith('2 I2C bus stuck: SDA low after 9 SCL pulses'))).toBe(true);
    const [ok] = await c.waitFor((f): f is DeviceFrame & { kind: 'log' } => f.kind === 'log' && /^setup OK after \d+ tries$/.test(f.text), 0, 12_000);
    expect(ok.level).toBe(0);
    const [good, at] = await c.waitFor((f): f is InfoFrame => isInfo(f) && (f.status & STATUS_IMU_OK) !== 0, 0, 12_000);
    expect(infoSetupState(good)).toBe(0);
    await c.samples(at, 50);
  });

  it('INT never fires: polls INT_STATUS, INT_POLLING in the info, the wait reported lost', async () => {
    const c = await openFrameReader((await openVirtualTeensy({ faults: ['int-silent'] })).path);
    // The switch comes ~20 ms after set-up, with an info frame of its own (or the next periodic one).
    c.send({ kind: 'request_info' });
    await c.waitFor((f): f is InfoFrame => isInfo(f) && infoIntPolling(f), 0, 5000);
    const { logs, info, at } = await askInfo(c);
    expect(infoIntPolling(info)).toBe(true);
    expect(logs).toContain('1 no INT edge: polling INT_STATUS');
    expect(info.overruns).toBeGreaterThanOrEqual(14);
    const samples = await c.samples(at, 300);
    // seq counts lost samples too, so seq over t_us is the MPU's rate; t_us is the poll time
    // (late by up to a loop pass), hence the wider bound than with INT.
    const rate = (((samples[299].seq - samples[0].seq + 65536) % 65536) / ((samples[299].tUs - samples[0].tUs) >>> 0)) * 1e6;
    expect(rate).toBeGreaterThan(980);
    expect(rate).toBeLessThan(1020);
    // Any sample after a gap says OVERRUN.
    for (let i = 1; i < samples.length; i++) {
      if ((samples[i].seq - samples[i - 1].seq + 65536) % 65536 !== 1) expect(samples[i].flags & FLAG_OVERRUN).toBe(FLAG_OVERRUN);
    }
  });

  it('WHO_AM_I 0x70 (MPU-6500): accel and gyro stream, no magnetometer', async () => {
    const c = await openFrameReader((await openVirtualTeensy({ faults: ['who-am-i=0x70'] })).path);
    const { logs, info, at } = await askInfo(c);
    expect(logs).toContain('1 WHO_AM_I 0x70: MPU-6500, no magnetometer');
    expect([info.whoAmI, info.magWia, info.magRateHz]).toEqual([0x70, 0, 0]);
    expect(info.status & (STATUS_IMU_OK | STATUS_MAG_PRESENT)).toBe(STATUS_IMU_OK);
    const samples = await c.samples(at, 100);
    expect(samples.every((s) => (s.flags & FLAG_MAG_NEW) === 0)).toBe(true);
    expect(Math.hypot(...samples[99].acc)).toBeGreaterThan(2048 * 0.9);
  });

  it('MPU reset mid-stream: configuration re-applied, the silent time a seq gap with OVERRUN', async () => {
    const c = await openFrameReader((await openVirtualTeensy({ faults: ['mpu-reset-at=1.2'] })).path);
    const [log] = await c.waitFor((f): f is DeviceFrame & { kind: 'log' } => f.kind === 'log' && f.text.includes('config lost'), 0, 8000);
    expect(log.text).toBe('MPU config lost (reg 0x1A = 0x00): re-applied');
    // The MPU is silent from its reset until the watchdog (> 8 ms) finds the config lost.
    const { sample, gap } = await firstGap(c, 0, 6);
    expect(sample.flags & FLAG_OVERRUN).toBe(FLAG_OVERRUN);
    // How long the host process was descheduled adds to the gap on a busy machine: the firmware's
    // tests pin the exact count on the fake register map; here the loss must be visible, in order.
    expect(gap).toBeGreaterThanOrEqual(1);
    const { logs, info, at } = await askInfo(c);
    expect(logs).toContain('1 MPU config re-applied 1 time');
    expect([info.rateHz, info.gyroFsDps, info.accelFsG]).toEqual([1000, 2000, 16]);
    await c.samples(at, 50);
  });

  it('a 15 ms Wire stall: a seq gap of ~15 with OVERRUN, no fault reported', async () => {
    const c = await openFrameReader((await openVirtualTeensy({ faults: ['stall-at=1.2'] })).path);
    const { sample, gap } = await firstGap(c, 0, 10);
    expect(sample.flags & FLAG_OVERRUN).toBe(FLAG_OVERRUN);
    expect(gap).toBeLessThanOrEqual(22);  // 15 ms at 1 kHz: 14 or 15 lost, more if the host woke the stall late
    const { logs, info } = await askInfo(c);
    expect(logs).toEqual([]);
    expect(infoIntPolling(info)).toBe(false);
    expect(info.overruns).toBeGreaterThanOrEqual(gap - 1);
  });
});
