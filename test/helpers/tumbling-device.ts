/**
 * A synthetic board being calibrated: tumbled through every orientation (yaw, nod and tilt each
 * swinging ±180°, no rests, so the magnetometer sees the whole sphere within ~10 s of device
 * time), with a hard-iron offset and a USB serial number, paced by a clock that runs `speed`×
 * faster than real time so a calibration run takes a few seconds of a test.
 */
import { performance } from 'node:perf_hooks';
import type { Clock, TimerHandle } from '../../server/src/clock.js';
import { SyntheticSource } from '../../server/src/sources/synthetic-source.js';

/** Hard iron of the tumbling board, µT (sensor frame). */
export const TUMBLE_HARD_IRON: [number, number, number] = [18, -31, 12];

/** The system clock sped up `speed` times: time and timers both. */
export function fastClock(speed: number): Clock {
  const t0 = performance.now();
  return {
    now: () => t0 + (performance.now() - t0) * speed,
    setTimeout: (fn, ms) => setTimeout(fn, ms / speed) as unknown as TimerHandle,
    clearTimeout: (h) => clearTimeout(h as unknown as NodeJS.Timeout),
    setInterval: (fn, ms) => setInterval(fn, ms / speed) as unknown as TimerHandle,
    clearInterval: (h) => clearInterval(h as unknown as NodeJS.Timeout),
  };
}

/** A tumbling synthetic board (200 Hz, magnetometer at its 100 Hz); `still` keeps it lying still instead. */
export function tumblingDevice(o: { serialNumber?: string; speed?: number; still?: boolean } = {}): SyntheticSource {
  const amp = o.still === true ? 0 : Math.PI;
  return new SyntheticSource({
    rateHz: 200,
    serialNumber: o.serialNumber,
    magHardIron: TUMBLE_HARD_IRON,
    motion: { yawAmplitude: amp, pitchAmplitude: amp, rollAmplitude: amp, restS: 0, rampS: 0 },
    clock: fastClock(o.speed ?? 1),
  });
}
