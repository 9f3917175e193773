import { describe, it, expect, afterAll } from 'vitest';
import { ReplaySource } from '../../server/src/sources/replay-source.js';
import type { SourceStatus } from '../../server/src/sources/byte-source.js';
import { ImuError } from '../../server/src/errors.js';
import { binaryDump, tempDir } from './make-dump.js';
import { FakeClock } from '../helpers/fake-clock.js';

const tmp = tempDir();
afterAll(() => tmp.remove());

/** Plays `src` on `clock` to its end; resolves with the bytes and the clock time (ms after the open) of each chunk. */
async function playToEnd(src: ReplaySource, clock: FakeClock): Promise<{ bytes: Buffer; times: number[]; endMs: number }> {
  const parts: Buffer[] = [];
  const times: number[] = [];
  let ended = false;
  src.on('data', (c: Buffer) => {
    parts.push(c);
    times.push(clock.now());
  });
  src.on('end', () => (ended = true));
  const opened = waitStatus(src, 'open');
  src.start();
  await opened;
  while (!ended && clock.next()) {
    // each pending timer in due order
  }
  expect(ended).toBe(true);
  return { bytes: Buffer.concat(parts), times, endMs: clock.now() };
}

function waitStatus(src: ReplaySource, state: string): Promise<SourceStatus> {
  return new Promise((resolve, reject) => {
    const on = (st: SourceStatus): void => {
      if (st.state === 'error' && state !== 'error') reject(new Error(st.error?.message));
      if (st.state !== state) return;
      src.off('status', on);
      resolve(st);
    };
    src.on('status', on);
  });
}

const range = (n: number, step = 1): number[] => Array.from({ length: n }, (_, i) => i * step);

describe('ReplaySource', () => {
  const dump2s = binaryDump(2);
  const path2s = tmp.write('two-seconds.bin', dump2s);

  it('plays a 2 s binary dump byte for byte in 2 s, each sample in the millisecond it was recorded', async () => {
    const clock = new FakeClock();
    const src = new ReplaySource({ path: path2s, clock });
    const { bytes, times, endMs } = await playToEnd(src, clock);
    expect(bytes.equals(dump2s)).toBe(true);
    expect(endMs).toBe(2000);
    expect(times).toEqual(range(2001));
    expect(src.status().state).toBe('closed');
    expect(src.position().positionS).toBeCloseTo(2, 6);
  });

  it('plays twice as fast at speed 2', async () => {
    const clock = new FakeClock();
    const src = new ReplaySource({ path: path2s, speed: 2, clock });
    const { bytes, times, endMs } = await playToEnd(src, clock);
    expect(bytes.equals(dump2s)).toBe(true);
    expect(endMs).toBe(1000);
    expect(times).toEqual(range(1001));
  });

  it('pauses, resumes and changes speed without losing or repeating bytes', async () => {
    const clock = new FakeClock();
    const src = new ReplaySource({ path: path2s, clock });
    let got = 0;
    const parts: Buffer[] = [];
    src.on('data', (c: Buffer) => {
      got += c.length;
      parts.push(c);
    });
    let ended = false;
    src.once('end', () => (ended = true));
    const opened = waitStatus(src, 'open');
    src.start();
    await opened;
    clock.advance(300);
    src.pause();
    const atPause = got;
    const pos = src.position();
    expect(pos.paused).toBe(true);
    expect(pos.positionS).toBe(0.3);
    expect(pos.durationS).toBeCloseTo(2, 6);
    clock.advance(250);
    expect(got).toBe(atPause);
    expect(src.position().positionS).toBe(pos.positionS);
    src.resume();
    src.setSpeed(10);
    expect(src.position().speed).toBe(10);
    // The remaining 1.7 s at 10×: 170 ms.
    clock.advance(169);
    expect(ended).toBe(false);
    clock.advance(1);
    expect(ended).toBe(true);
    expect(Buffer.concat(parts).equals(dump2s)).toBe(true);
    expect(() => src.setSpeed(11)).toThrow(ImuError);
  });

  it('loops: the output is the file over and over', async () => {
    const clock = new FakeClock();
    const short = binaryDump(0.05);
    const src = new ReplaySource({ path: tmp.write('short.bin', short), loop: true, speed: 2, clock });
    const parts: Buffer[] = [];
    let ended = false;
    let bytes = 0;
    const loopsAt: number[] = [];
    src.on('data', (c: Buffer) => {
      parts.push(c);
      bytes += c.length;
    });
    src.on('end', () => (ended = true));
    src.on('loop', () => loopsAt.push(bytes));
    const opened = waitStatus(src, 'open');
    src.start();
    await opened;
    // A pass is 51 ms of media (50 ms and one sample period): at speed 2, 250 ms hold passes 0..9.
    clock.advance(250);
    await src.stop();
    const out = Buffer.concat(parts);
    expect(ended).toBe(false);
    // 'loop' comes exactly between the last byte of a pass and the first of the next.
    expect(loopsAt).toEqual(range(9).map((i) => (i + 1) * short.length));
    for (let off = 0; off + short.length <= out.length; off += short.length) {
      expect(out.subarray(off, off + short.length).equals(short)).toBe(true);
    }
    expect(clock.pending()).toEqual([]);
  });

  it('paces a text dump at textRateHz', async () => {
    const clock = new FakeClock();
    const lines = Array.from({ length: 40 }, (_, i) => `QC 1.000 0.000 0.000 ${(i / 100).toFixed(3)}\n`).join('');
    const src = new ReplaySource({ path: tmp.write('course.txt', lines), textRateHz: 100, clock });
    const { bytes, times, endMs } = await playToEnd(src, clock);
    expect(bytes.toString()).toBe(lines);
    expect(src.format()).toBe('text');
    // One line every 10 ms: 39 line periods = 390 ms.
    expect(endMs).toBe(390);
    expect(times).toEqual(range(40, 10));
  });

  it('reports a missing or empty file as IMU_ERR_FILE without throwing', async () => {
    const missing = new ReplaySource({ path: `${tmp.dir}/no-such.bin` });
    const failed = waitStatus(missing, 'error');
    expect(() => missing.start()).not.toThrow();
    const st = await failed;
    expect(st.error?.code).toBe('IMU_ERR_FILE');
    expect(st.error?.message).toContain('no-such.bin');
    expect(missing.write(Buffer.from([1]))).toBe(false);
    await missing.stop();

    const empty = new ReplaySource({ path: tmp.write('empty.bin', '') });
    const failedEmpty = waitStatus(empty, 'error');
    empty.start();
    expect((await failedEmpty).error?.code).toBe('IMU_ERR_FILE');
  });

  it('rejects bad options naming the option', () => {
    expect(() => new ReplaySource({ path: path2s, speed: 0 })).toThrow(/speed/);
    expect(() => new ReplaySource({ path: path2s, textRateHz: 0 })).toThrow(/textRateHz/);
    expect(() => new ReplaySource({ path: '' })).toThrow(/path/);
  });
});
