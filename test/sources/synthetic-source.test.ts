import { describe, it, expect } from 'vitest';
import { SyntheticSource } from '../../server/src/sources/synthetic-source.js';
import { FrameDecoderCore } from '../../server/src/protocol/frame-decoder.js';
import { encodeCommand } from '../../server/src/protocol/frame-encoder.js';
import { UnitConverter } from '../../server/src/protocol/unit-converter.js';
import type { AckFrame, DeviceFrame, InfoFrame } from '../../server/src/protocol/frames.js';
import { FLAG_MAG_NEW, STATUS_STREAMING } from '../../server/src/protocol/frames.js';
import { quatAngleBetween, quatIntegrateGyro, quatRotateInverse, type Quat } from '../../server/src/math/quat.js';
import { vec3Norm, type Vec3 } from '../../server/src/math/vec3.js';
import type { ImuSample } from '../../server/src/sample.js';
import { ImuError } from '../../server/src/errors.js';
import { FakeClock } from '../helpers/fake-clock.js';

/** Decodes wire bytes with the real decoder and unit converter. */
function decode(bytes: Uint8Array): { frames: DeviceFrame[]; samples: ImuSample[]; decoder: FrameDecoderCore } {
  const decoder = new FrameDecoderCore();
  const converter = new UnitConverter();
  const frames: DeviceFrame[] = [];
  const samples: ImuSample[] = [];
  decoder.push(bytes, (f) => {
    frames.push(f);
    const s = converter.feed(f);
    if (s) samples.push(s);
  });
  return { frames, samples, decoder };
}

const maxAbsDiff = (a: Readonly<Vec3>, b: Readonly<Vec3>): number =>
  Math.max(Math.abs(a[0] - b[0]), Math.abs(a[1] - b[1]), Math.abs(a[2] - b[2]));

describe('SyntheticSource', () => {
  it('emits valid frames: info first and once a second, samples at rateHz with consecutive seq', () => {
    const src = new SyntheticSource({ startUs: 0xffffffff - 500_000 });
    const { frames, samples, decoder } = decode(src.generate(2.5));
    expect(frames[0].kind).toBe('info');
    const info = frames[0] as InfoFrame;
    expect(info).toMatchObject({ rateHz: 1000, gyroFsDps: 2000, accelFsG: 16, protocol: 1, whoAmI: 0x71 }); // the firmware's defaults
    expect(frames.filter((f) => f.kind === 'info').length).toBe(3); // t = 0, 1, 2 s
    expect(samples.length).toBe(2501);
    expect(decoder.counters).toMatchObject({ crc_errors: 0, resyncs: 0, bad_frames: 0, lost: 0, resets: 0 });
    for (let i = 1; i < samples.length; i++) {
      expect(samples[i].seq).toBe(i);
      expect(samples[i].dt).toBeCloseTo(0.001, 9); // across the u32 wrap too
    }
    // Magnetometer at 100 Hz: every tenth sample is new.
    const magNew = samples.filter((s) => (s.flags & FLAG_MAG_NEW) !== 0).length;
    expect(magNew).toBe(251);
  });

  it('encodes counts that convert back to the true motion plus bias and noise', () => {
    const bias: Vec3 = [0.02, -0.01, 0.005];
    const src = new SyntheticSource({ gyroBias: bias, seed: 7 });
    const { samples } = decode(src.generate(8));
    let restSamples = 0;
    let restAccNorm = 0;
    const restGyr: Vec3 = [0, 0, 0];
    for (const s of samples) {
      const truth = src.truthAt(s.t);
      const trueGyr: Vec3 = [truth.omega[0] + bias[0], truth.omega[1] + bias[1], truth.omega[2] + bias[2]];
      // 6σ noise + one LSB of quantisation
      expect(maxAbsDiff(s.gyr, trueGyr)).toBeLessThan(6 * 0.0025 + 0.0011);
      const g = quatRotateInverse(truth.q, [0, 0, 9.80665]);
      expect(maxAbsDiff(s.acc, g)).toBeLessThan(6 * 0.04 + 0.0012);
      if (s.mag) {
        const m = quatRotateInverse(truth.q, [0, 20, -45]);
        expect(maxAbsDiff(s.mag, m)).toBeLessThan(6 * 0.4 + 0.2);
      }
      if (truth.rest) {
        restSamples++;
        restAccNorm += vec3Norm(s.acc);
        for (let k = 0; k < 3; k++) restGyr[k] += s.gyr[k];
      }
    }
    // The default motion rests for the last 2 s of each 8 s cycle.
    expect(restSamples).toBeGreaterThan(1900);
    expect(restAccNorm / restSamples).toBeCloseTo(9.80665, 2);
    for (let k = 0; k < 3; k++) expect(restGyr[k] / restSamples).toBeCloseTo(bias[k], 3);
  });

  it('has a gyro that integrates to the true orientation', () => {
    const src = new SyntheticSource({ gyroBias: [0, 0, 0], seed: 3 });
    const { samples } = decode(src.generate(6));
    const q: Quat = [...src.truthAt(0).q] as Quat;
    let moved = 0;
    for (let i = 1; i < samples.length; i++) {
      quatIntegrateGyro(q, samples[i].gyr, samples[i].dt, q);
      moved = Math.max(moved, quatAngleBetween(src.truthAt(0).q, src.truthAt(samples[i].t).q));
    }
    expect(moved).toBeGreaterThan(0.5); // it really moved
    expect(quatAngleBetween(q, src.truthAt(samples[samples.length - 1].t).q)).toBeLessThan(0.02);
  });

  it('is deterministic for a seed and different across seeds', () => {
    const a = new SyntheticSource({ seed: 42 }).generate(0.5);
    const b = new SyntheticSource({ seed: 42 }).generate(0.5);
    const c = new SyntheticSource({ seed: 43 }).generate(0.5);
    expect(a.equals(b)).toBe(true);
    expect(a.equals(c)).toBe(false);
  });

  it('answers SET_RATE, STOP and bad SET_RANGES like the firmware', async () => {
    const run = async (commands: Buffer[], ms: number): Promise<DeviceFrame[]> => {
      const clock = new FakeClock();
      const src = new SyntheticSource({ clock });
      const chunks: Buffer[] = [];
      src.on('data', (c: Buffer) => chunks.push(c));
      expect(src.write(commands[0])).toBe(false); // not started
      src.start();
      for (const c of commands) expect(src.write(c)).toBe(true);
      clock.advance(ms);
      await src.stop();
      return decode(Buffer.concat(chunks)).frames;
    };
    const frames = await run(
      [encodeCommand({ kind: 'set_rate', rateHz: 100 }), encodeCommand({ kind: 'set_ranges', gyroFsDps: 300, accelFsG: 4 })],
      150,
    );
    const acks = frames.filter((f): f is AckFrame => f.kind === 'ack');
    expect(acks.map((a) => [a.cmd, a.status])).toEqual([
      [0x13, 0],
      [0x14, 1],
    ]);
    const infos = frames.filter((f): f is InfoFrame => f.kind === 'info');
    expect(infos.map((i) => i.rateHz)).toEqual([1000, 100, 100]); // power-up, then one per ack
    const tUs = frames.flatMap((f) => (f.kind === 'sample' ? [f.tUs] : []));
    expect(tUs.length).toBeGreaterThan(3);
    expect(tUs[tUs.length - 1] - tUs[tUs.length - 2]).toBe(10_000);

    const stopped = await run([encodeCommand({ kind: 'stop' })], 100);
    const afterAck = stopped.slice(stopped.findIndex((f) => f.kind === 'ack'));
    expect(afterAck.some((f) => f.kind === 'sample')).toBe(false);
    const last = stopped.filter((f): f is InfoFrame => f.kind === 'info').at(-1)!;
    expect(last.status & STATUS_STREAMING).toBe(0);
  });

  it('streams in real time through the pacer: one sample per period of the clock', async () => {
    const clock = new FakeClock();
    const src = new SyntheticSource({ rateHz: 500, clock });
    const chunks: Buffer[] = [];
    const times: number[] = [];
    src.on('data', (c: Buffer) => {
      chunks.push(c);
      times.push(clock.now());
    });
    src.start();
    expect(src.status().state).toBe('open');
    clock.advance(400);
    await src.stop();
    expect(src.status().state).toBe('closed');
    expect(clock.pending()).toEqual([]);
    const { frames, samples } = decode(Buffer.concat(chunks));
    expect(frames[0].kind).toBe('info');
    // 0..400 ms at 500 Hz: 201 samples, each in its own 2 ms step.
    expect(samples.length).toBe(201);
    expect(times).toEqual(Array.from({ length: 201 }, (_, i) => 2 * i));
  });

  it('rejects bad options naming the option', () => {
    for (const [opts, name] of [
      [{ rateHz: 2000 }, 'rateHz'],
      [{ gyroFsDps: 300 }, 'gyroFsDps'],
      [{ gyroBias: [0, 0] as unknown as Vec3 }, 'gyroBias'],
      [{ magNoise: -1 }, 'magNoise'],
    ] as const) {
      expect(() => new SyntheticSource(opts)).toThrow(ImuError);
      expect(() => new SyntheticSource(opts)).toThrow(name);
    }
  });
});
