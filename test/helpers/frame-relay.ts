/**
 * A link between a device and the bridge that delivers every device frame twice: it reads the
 * device's pty with serialport, cuts the stream at each 0x00 (the frame delimiter of
 * docs/protocol.md: nothing else of the protocol is used) and writes each frame, delimiter
 * included, two times into a socat pty pair whose other end the bridge opens. Host bytes go to
 * the device unchanged, so handshake and commands work through it. Closed at the end of the test.
 */
import { onTestFinished } from 'vitest';
import { SerialPort } from 'serialport';
import { openPtyPair } from './pty.js';

/** A running relay. */
export interface DoublingRelay {
  /** The path the bridge opens. */
  readonly path: string;
  /** Everything written towards the bridge (each frame twice), in order. */
  bytes(): Buffer;
  /** Device frames seen (each written twice). */
  readonly frames: number;
  /** Stops forwarding device bytes (the device keeps running). */
  pause(): void;
  close(): Promise<void>;
}

function openPort(path: string): Promise<SerialPort> {
  const port = new SerialPort({ path, baudRate: 115200, autoOpen: false });
  return new Promise((resolve, reject) => port.open((err) => (err ? reject(err) : resolve(port))));
}

const closePort = (p: SerialPort): Promise<void> => new Promise((r) => (p.isOpen ? p.close(() => r()) : r()));

/** Relays `devicePath` to a new pty, doubling every frame. */
export async function openDoublingRelay(devicePath: string): Promise<DoublingRelay> {
  const pair = await openPtyPair();
  const device = await openPort(devicePath);
  const bridge = await openPort(pair.b);
  const out: Buffer[] = [];
  let partial: Buffer | null = null; // null: not yet at a frame boundary (joined mid-frame)
  let frames = 0;
  let paused = false;
  device.on('data', (chunk: Buffer) => {
    if (paused) return;
    let start = 0;
    for (let i = 0; i < chunk.length; i++) {
      if (chunk[i] !== 0) continue;
      const piece = chunk.subarray(start, i + 1);
      start = i + 1;
      if (partial === null) {
        partial = Buffer.alloc(0); // the bytes before the first delimiter are a frame's tail
        continue;
      }
      const frame = Buffer.concat([partial, piece]);
      partial = Buffer.alloc(0);
      if (frame.length > 1) frames++;
      const twice = Buffer.concat([frame, frame]);
      out.push(twice);
      bridge.write(twice);
    }
    if (partial !== null && start < chunk.length) partial = Buffer.concat([partial, chunk.subarray(start)]);
  });
  bridge.on('data', (chunk: Buffer) => device.write(chunk));
  // The device unplugged (the test stopped it) or the bridge closed: the relay just stops.
  device.on('error', () => undefined);
  bridge.on('error', () => undefined);
  const relay: DoublingRelay = {
    path: pair.a,
    bytes: () => Buffer.concat(out),
    get frames() {
      return frames;
    },
    pause: () => {
      paused = true;
    },
    close: async () => {
      await closePort(bridge);
      await closePort(device);
      await pair.close();
    },
  };
  onTestFinished(() => relay.close());
  return relay;
}
