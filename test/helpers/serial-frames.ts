/**
 * A serial device read with the real serialport and our frame decoder: every decoded frame kept in
 * arrival order, commands encoded as the host sends them, waits for a frame that matches. Closed
 * at the end of the test that opened it.
 */
import { onTestFinished } from 'vitest';
import { SerialPort } from 'serialport';
import { FrameDecoderCore } from '../../server/src/protocol/frame-decoder.js';
import { encodeCommand } from '../../server/src/protocol/frame-encoder.js';
import type { AckFrame, DeviceFrame, HostCommand, InfoFrame, LogFrame, SampleFrame } from '../../server/src/protocol/frames.js';

/** An open port and what came out of it. */
export interface FrameReader {
  readonly frames: DeviceFrame[];
  readonly decoder: FrameDecoderCore;
  send(c: HostCommand): void;
  /** The first frame at index ≥ `from` that matches, and its index; rejects after `timeoutMs`. */
  waitFor<T extends DeviceFrame>(pred: (f: DeviceFrame) => f is T, from?: number, timeoutMs?: number): Promise<[T, number]>;
  /** The first `count` sample frames at index ≥ `from`. */
  samples(from: number, count: number, timeoutMs?: number): Promise<SampleFrame[]>;
  close(): Promise<void>;
}

export const isInfo = (f: DeviceFrame): f is InfoFrame => f.kind === 'info';
export const isSample = (f: DeviceFrame): f is SampleFrame => f.kind === 'sample';
export const isLog = (f: DeviceFrame): f is LogFrame => f.kind === 'log';
/** An ack of command type `cmd`. */
export const isAck =
  (cmd: number) =>
  (f: DeviceFrame): f is AckFrame =>
    f.kind === 'ack' && f.cmd === cmd;

const sleep = (ms: number): Promise<void> => new Promise((r) => setTimeout(r, ms));

/** Opens `path` (a pty) and decodes everything it sends. */
export async function openFrameReader(path: string): Promise<FrameReader> {
  const port = new SerialPort({ path, baudRate: 115200, autoOpen: false });
  await new Promise<void>((resolve, reject) => port.open((err) => (err ? reject(err) : resolve())));
  const decoder = new FrameDecoderCore();
  const frames: DeviceFrame[] = [];
  port.on('data', (chunk: Buffer) => decoder.push(chunk, (f) => frames.push(f)));
  const reader: FrameReader = {
    frames,
    decoder,
    send: (c) => port.write(encodeCommand(c)),
    async waitFor<T extends DeviceFrame>(pred: (f: DeviceFrame) => f is T, from = 0, timeoutMs = 5000): Promise<[T, number]> {
      const deadline = Date.now() + timeoutMs;
      for (;;) {
        for (let i = from; i < frames.length; i++) {
          const f = frames[i];
          if (pred(f)) return [f, i];
        }
        if (Date.now() > deadline) throw new Error(`no matching frame within ${timeoutMs} ms (${frames.length} frames)`);
        await sleep(10);
      }
    },
    async samples(from, count, timeoutMs = 10_000) {
      const deadline = Date.now() + timeoutMs;
      for (;;) {
        const s = frames.slice(from).filter(isSample);
        if (s.length >= count) return s.slice(0, count);
        if (Date.now() > deadline) throw new Error(`only ${s.length} of ${count} samples within ${timeoutMs} ms`);
        await sleep(20);
      }
    },
    close: () => new Promise<void>((resolve) => (port.isOpen ? port.close(() => resolve()) : resolve())),
  };
  try {
    onTestFinished(() => reader.close());
  } catch {
    // opened outside a test: the caller closes it
  }
  return reader;
}
