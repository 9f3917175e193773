/**
 * A scripted device: frames encoded by the firmware core's own encoders (`make -C firmware
 * frame-script`, firmware/test/frame_script.cpp), for end-to-end cases the virtual Teensy cannot
 * reach in a test's time (a seq crossing 65535) or does not speak (another protocol version).
 * The host's encoder and decoder play no part in making these bytes.
 */
import { spawnSync } from 'node:child_process';
import { existsSync, mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { FIRMWARE_DIR } from '../../server/src/sources/virtual-teensy.js';

const BINARY = join(FIRMWARE_DIR, 'build', 'host', 'imu_frame_script');

/** Builds the scripted device (a no-op when up to date); make runs under flock, as the virtual Teensy's build does. */
export function buildFrameScript(): void {
  mkdirSync(join(FIRMWARE_DIR, 'build'), { recursive: true });
  const r = spawnSync('flock', [join(FIRMWARE_DIR, 'build', '.frame-script.lock'), 'make', '--no-print-directory', '-j2', '-C', FIRMWARE_DIR, 'frame-script'], { encoding: 'utf8' });
  if (r.status !== 0 || !existsSync(BINARY)) throw new Error(`make -C firmware frame-script failed:\n${r.stdout}${r.stderr}`);
}

/** A sample frame's fields (docs/protocol.md 0x01), raw counts. */
export interface ScriptSample {
  flags?: number;
  seq: number;
  tUs: number;
  acc?: [number, number, number];
  gyr?: [number, number, number];
  mag?: [number, number, number];
}

/** An info frame's fields (docs/protocol.md 0x02); defaults: a healthy protocol-1 board at 1 kHz, ±2000 °/s, ±16 g. */
export interface ScriptInfo {
  protocol?: number;
  fw?: [number, number, number];
  whoAmI?: number;
  magWia?: number;
  status?: number;
  gyroFsDps?: number;
  accelFsG?: number;
  dlpfCfg?: number;
  rateHz?: number;
  magRateHz?: number;
  asa?: [number, number, number];
  overruns?: number;
  i2cErrors?: number;
}

/** The script line of a sample frame (a board lying flat: +1 g on z at ±16 g). */
export function sampleLine(s: ScriptSample): string {
  const acc = s.acc ?? [0, 0, 2048];
  const gyr = s.gyr ?? [0, 0, 0];
  const mag = s.mag ?? [100, 200, -300];
  return ['sample', s.flags ?? 0, s.seq & 0xffff, s.tUs >>> 0, ...acc, ...gyr, ...mag].join(' ');
}

/** The script line of an info frame. */
export function infoLine(i: ScriptInfo = {}): string {
  const fw = i.fw ?? [1, 2, 0];
  const asa = i.asa ?? [176, 178, 165];
  // STREAMING | MAG_PRESENT | IMU_OK | MAG_16BIT, SETUP done
  return ['info', i.protocol ?? 1, ...fw, i.whoAmI ?? 0x71, i.magWia ?? 0x48, i.status ?? 0x0f, i.gyroFsDps ?? 2000, i.accelFsG ?? 16, i.dlpfCfg ?? 1, i.rateHz ?? 1000, i.magRateHz ?? 100, ...asa, i.overruns ?? 0, i.i2cErrors ?? 0].join(' ');
}

/** The wire bytes the firmware's encoders make of `lines`. */
export function scriptFrames(lines: readonly string[]): Buffer {
  const r = spawnSync(BINARY, [], { input: lines.join('\n') + '\n', maxBuffer: 64 * 1024 * 1024 });
  if (r.status !== 0) throw new Error(`imu_frame_script failed: ${String(r.stderr)}`);
  return r.stdout;
}
