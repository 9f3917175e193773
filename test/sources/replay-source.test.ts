import { describe, it, expect, afterAll } from 'vitest';
import { performance } from 'node:perf_hooks';
import { ReplaySource } from '../../server/src/sources/replay-source.js';
import type { SourceStatus } from '../../server/src/sources/byte-source.js';
import { ImuError } from '../../server/src/errors.js';
import { binaryDump, tempDir } from './make-dump.js';

const tmp = tempDir();
afterAll(() => tmp.remove());

const sleep = (ms: number): Promise<void> => new Promise((r) => setTimeout(r, ms));

/** Plays `src` to its end; resolves with the bytes, the chunk count and the wall time, ms. */
function playToEnd(src: ReplaySource): Promise<{ bytes: Buffer; chunks: number; ms: number }> {
  return new Promise((resolve, reject) => {
    const parts: Buffer[] = [];
    let t0 = 0;
    src.on('status', (st: SourceStatus) => {
      if (st.state === 'open') t0 = performance.now();
      if (st.state === 'error') reject(new Error(st.error?.message));
    });
    src.on('data', (c: Buffer) => parts.push(c));
    src.on('end', () => resolve({ bytes: Buffer.concat(parts), chunks: parts.length, ms: performance.now() - t0 }));
    src.start();
  });
}

function waitStatus(src: ReplaySource, state: string): Promise<SourceStatus> {
  return new Promise((resolve) => {
    const on = (st: SourceStatus): void => {
      if (st.state !== state) return;
      src.off('status', on);
      resolve(st);
    };
    src.on('status', on);
  });
}

describe('ReplaySource', () => {
  const dump2s = binaryDump(2);
  const path2s = tmp.write('two-seconds.bin', dump2s);

  it('plays a 2 s binary dump byte for byte in about 2 s, in small chunks', async () => {
    const src = new ReplaySource({ path: path2s });
    const { bytes, chunks, ms } = await playToEnd(src);
    expect(bytes.equals(dump2s)).toBe(true);
    // Never faster than the recording; slower only by what a loaded machine stalls the event loop.
    expect(ms).toBeGreaterThan(2000 * 0.7);
    expect(ms).toBeLessThan(2000 * 1.8);
    // Paced, not dumped at once: at least one chunk per 10 ms.
    expect(chunks).toBeGreaterThan(200);
    expect(src.status().state).toBe('closed');
    expect(src.position().position_s).toBeCloseTo(2, 6);
  });

  it('plays twice as fast at speed 2', async () => {
    const src = new ReplaySource({ path: path2s, speed: 2 });
    const { bytes, ms } = await playToEnd(src);
    expect(bytes.equals(dump2s)).toBe(true);
    expect(ms).toBeGreaterThan(1000 * 0.7);
    expect(ms).toBeLessThan(1000 * 1.8); // speed ignored would take 2000 ms
  });

  it('pauses, resumes and changes speed without losing or repeating bytes', async () => {
    const src = new ReplaySource({ path: path2s });
    let got = 0;
    const parts: Buffer[] = [];
    src.on('data', (c: Buffer) => {
      got += c.length;
      parts.push(c);
    });
    const ended = new Promise<void>((r) => src.once('end', () => r()));
    const opened = waitStatus(src, 'open');
    src.start();
    await opened;
    await sleep(300);
    src.pause();
    const atPause = got;
    const pos = src.position();
    expect(pos.paused).toBe(true);
    expect(pos.position_s).toBeGreaterThan(0.15);
    expect(pos.position_s).toBeLessThan(0.6);
    expect(pos.duration_s).toBeCloseTo(2, 6);
    await sleep(250);
    expect(got).toBe(atPause);
    expect(src.position().position_s).toBe(pos.position_s);
    src.resume();
    src.setSpeed(10);
    expect(src.position().speed).toBe(10);
    await ended;
    expect(Buffer.concat(parts).equals(dump2s)).toBe(true);
    expect(() => src.setSpeed(11)).toThrow(ImuError);
  });

  it('loops: the output is the file over and over', async () => {
    const short = binaryDump(0.05);
    const src = new ReplaySource({ path: tmp.write('short.bin', short), loop: true, speed: 2 });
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
    src.start();
    await sleep(250);
    await src.stop();
    const out = Buffer.concat(parts);
    expect(ended).toBe(false);
    expect(out.length).toBeGreaterThan(2 * short.length);
    // 'loop' comes exactly between the last byte of a pass and the first of the next.
    expect(loopsAt.length).toBeGreaterThanOrEqual(Math.floor(out.length / short.length) - 1);
    loopsAt.forEach((at, i) => expect(at).toBe((i + 1) * short.length));
    for (let off = 0; off + short.length <= out.length; off += short.length) {
      expect(out.subarray(off, off + short.length).equals(short)).toBe(true);
    }
  });

  it('paces a text dump at textRateHz', async () => {
    const lines = Array.from({ length: 40 }, (_, i) => `QC 1.000 0.000 0.000 ${(i / 100).toFixed(3)}\n`).join('');
    const src = new ReplaySource({ path: tmp.write('course.txt', lines), textRateHz: 100 });
    const { bytes, ms } = await playToEnd(src);
    expect(bytes.toString()).toBe(lines);
    expect(src.format()).toBe('text');
    // 39 line periods = 390 ms
    expect(ms).toBeGreaterThan(390 * 0.7);
    expect(ms).toBeLessThan(390 * 2.5); // unpaced would take ~0 ms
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
