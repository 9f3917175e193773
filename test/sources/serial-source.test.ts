import { describe, it, expect, afterEach } from 'vitest';
import { randomBytes } from 'node:crypto';
import { SerialPort } from 'serialport';
import { SerialSource } from '../../server/src/sources/serial-source.js';
import type { SourceStatus } from '../../server/src/sources/byte-source.js';
import type { RawPortInfo } from '../../server/src/sources/port-info.js';
import { openPtyPair } from '../helpers/pty.js';
import { FakeClock, settle } from '../helpers/fake-clock.js';
import { ImuError } from '../../server/src/errors.js';
import { mkdirSync, mkdtempSync, realpathSync, rmSync, symlinkSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { basename, join } from 'node:path';

const sources: SerialSource[] = [];
const devices: SerialPort[] = [];

afterEach(async () => {
  await Promise.all(sources.splice(0).map((s) => s.stop()));
  await Promise.all(devices.splice(0).map((d) => new Promise<void>((r) => (d.isOpen ? d.close(() => r()) : r()))));
});

function track(s: SerialSource): SerialSource {
  sources.push(s);
  s.on('error', () => undefined);
  return s;
}

/** Resolves with the first status matching `pred` (the current one included). */
function waitStatus(s: SerialSource, pred: (st: SourceStatus) => boolean, timeoutMs = 3000): Promise<SourceStatus> {
  if (pred(s.status())) return Promise.resolve(s.status());
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => {
      s.off('status', on);
      reject(new Error(`status not reached; last: ${JSON.stringify(s.status())}`));
    }, timeoutMs);
    const on = (st: SourceStatus): void => {
      if (!pred(st)) return;
      clearTimeout(timer);
      s.off('status', on);
      resolve(st);
    };
    s.on('status', on);
  });
}

/** Resolves once `pred` holds (checked every event-loop turn): real I/O finishing while the fake clock stands still. */
async function until(pred: () => boolean, timeoutMs = 3000): Promise<void> {
  const end = Date.now() + timeoutMs;
  while (!pred()) {
    if (Date.now() > end) throw new Error('condition not reached');
    await settle();
  }
}

/** Opens the "device" end of a pty pair. */
async function openDevice(path: string): Promise<SerialPort> {
  const d = new SerialPort({ path, baudRate: 115200, autoOpen: false });
  await new Promise<void>((resolve, reject) => d.open((err) => (err ? reject(err) : resolve())));
  d.on('error', () => undefined);
  devices.push(d);
  return d;
}

/** Collects `n` bytes of 'data' from `s`. */
function collect(s: SerialSource, n: number, timeoutMs = 3000): Promise<Buffer> {
  return new Promise((resolve, reject) => {
    const chunks: Buffer[] = [];
    let got = 0;
    const timer = setTimeout(() => {
      s.off('data', on);
      reject(new Error(`only ${got} of ${n} bytes arrived`));
    }, timeoutMs);
    const on = (c: Buffer): void => {
      chunks.push(c);
      got += c.length;
      if (got >= n) {
        clearTimeout(timer);
        s.off('data', on);
        resolve(Buffer.concat(chunks));
      }
    };
    s.on('data', on);
  });
}

describe('SerialSource on a socat pseudo-terminal', () => {
  it('forwards every byte intact and in order', async () => {
    const pair = await openPtyPair();
    const src = track(new SerialSource({ path: pair.a, silenceTimeoutMs: 0 }));
    src.start();
    await waitStatus(src, (st) => st.state === 'open');
    const dev = await openDevice(pair.b);
    const payload = randomBytes(48 * 1024);
    const received = collect(src, payload.length);
    // In pieces, like a device sending frames.
    for (let i = 0; i < payload.length; i += 1000) dev.write(payload.subarray(i, i + 1000));
    const got = await received;
    expect(got.length).toBe(payload.length);
    expect(got.equals(payload)).toBe(true);
  });

  it('sends command bytes to the device and refuses them when not open', async () => {
    const pair = await openPtyPair();
    const src = track(new SerialSource({ path: pair.a, silenceTimeoutMs: 0 }));
    expect(src.write(Buffer.from([1, 2, 3]))).toBe(false);
    src.start();
    await waitStatus(src, (st) => st.state === 'open');
    const dev = await openDevice(pair.b);
    const got = new Promise<Buffer>((resolve) => dev.once('data', resolve));
    expect(src.write(Buffer.from([0x10, 0x20, 0x00]))).toBe(true);
    expect([...(await got)]).toEqual([0x10, 0x20, 0x00]);
  });

  it('survives an unplug: waiting with IMU_ERR_PORT_CLOSED, then reopens the same path by itself', async () => {
    const pair = await openPtyPair();
    const src = track(new SerialSource({ path: pair.a, silenceTimeoutMs: 0, reconnect: { initialMs: 50, maxMs: 200 } }));
    const seen: SourceStatus[] = [];
    src.on('status', (st: SourceStatus) => seen.push(st));
    src.start();
    await waitStatus(src, (st) => st.state === 'open');
    let dev = await openDevice(pair.b);
    const first = collect(src, 3);
    dev.write(Buffer.from('abc'));
    expect((await first).toString()).toBe('abc');

    // Killed right after a chunk: the next read finds a hung-up tty (see presenceCheckMs).
    await pair.kill();
    const lost = await waitStatus(src, (st) => st.state === 'waiting');
    expect(lost.error?.code).toBe('IMU_ERR_PORT_CLOSED');
    expect(lost.error?.message).toContain(pair.a);
    expect(src.write(Buffer.from([1]))).toBe(false);

    // Stay unplugged across a few retries, then replug.
    await new Promise((r) => setTimeout(r, 300));
    expect(src.status().state).toBe('waiting');
    await pair.restart();
    const back = await waitStatus(src, (st) => st.state === 'open');
    expect(back.reconnects).toBe(1);
    expect(back.error).toBeUndefined();
    dev = await openDevice(pair.b);
    const second = collect(src, 3);
    dev.write(Buffer.from('xyz'));
    expect((await second).toString()).toBe('xyz');
    // The unplug was reported once, not once per retry.
    expect(seen.filter((st) => st.error?.code === 'IMU_ERR_PORT_CLOSED' && st.state === 'waiting').length).toBe(1);
  });

  it('reports a silent port with IMU_ERR_PORT_SILENT after exactly silenceTimeoutMs and reopens it after the backoff', async () => {
    const pair = await openPtyPair();
    const clock = new FakeClock();
    const src = track(new SerialSource({ path: pair.a, silenceTimeoutMs: 200, presenceCheckMs: 0, reconnect: { initialMs: 20, maxMs: 100 }, clock }));
    src.start();
    await waitStatus(src, (st) => st.state === 'open');
    expect(clock.pending()).toEqual([200]);
    const dev = await openDevice(pair.b);
    // A byte at 150 ms keeps the watchdog quiet: it re-arms for the rest, due 200 ms after that byte.
    clock.advance(150);
    const got = collect(src, 1);
    dev.write(Buffer.from([1]));
    await got;
    clock.advance(50);
    expect(src.status().state).toBe('open');
    expect(clock.pending()).toEqual([350]);
    // …silence trips it at 350 ms, and the reopen is scheduled one initial backoff later.
    clock.advance(149);
    expect(src.status().state).toBe('open');
    const silentSeen = waitStatus(src, (st) => st.error?.code === 'IMU_ERR_PORT_SILENT');
    clock.advance(1);
    const silent = await silentSeen;
    expect(silent.state).toBe('waiting');
    expect(silent.error?.message).toContain('200 ms');
    await until(() => clock.pending().length > 0);
    expect(clock.pending()).toEqual([370]);
    const reopened = waitStatus(src, (st) => st.state === 'open');
    clock.advance(20);
    expect((await reopened).reconnects).toBe(1);
    expect(clock.pending()).toEqual([570]);
  });

  it('waits for a port that does not exist, with a clear message, no throw and exponential backoff', async () => {
    const path = `/tmp/imu-no-such-port-${process.pid}`;
    const clock = new FakeClock();
    const src = track(new SerialSource({ path, reconnect: { initialMs: 20, maxMs: 50 }, clock }));
    expect(() => src.start()).not.toThrow();
    const st = await waitStatus(src, (s) => s.state === 'waiting');
    expect(st.error?.code).toBe('IMU_ERR_PORT_OPEN');
    expect(st.error?.message).toContain(path);
    expect(st.error?.message).toMatch(/no such file/i);
    // Attempts at 0, 20, 60, 110, 160 ms: the delay doubles from 20 ms up to 50 ms.
    const attempts: number[] = [];
    for (let i = 0; i < 4; i++) {
      await until(() => clock.pending().length > 0);
      attempts.push(clock.pending()[0]);
      clock.next();
    }
    expect(attempts).toEqual([20, 60, 110, 160]);
    await src.stop();
    expect(src.status().state).toBe('closed');
    expect(clock.pending()).toEqual([]);
    await src.stop();
  });

  it('learns the USB serial number behind an explicit --port path from sysfs', async () => {
    const pair = await openPtyPair();
    // A fake sysfs in which the pty's tty is a USB CDC device with a serial number.
    const sys = mkdtempSync(join(tmpdir(), 'imu-sys-'));
    const usb = join(sys, 'devices', 'usb1', '1-1');
    mkdirSync(join(usb, '1-1:1.0'), { recursive: true });
    writeFileSync(join(usb, 'idVendor'), '16c0\n');
    writeFileSync(join(usb, 'idProduct'), '0483\n');
    writeFileSync(join(usb, 'serial'), '1234560\n');
    const tty = join(sys, 'class', 'tty', basename(realpathSync(pair.a)));
    mkdirSync(tty, { recursive: true });
    symlinkSync(join(usb, '1-1:1.0'), join(tty, 'device'));
    try {
      const src = track(new SerialSource({ path: pair.a, silenceTimeoutMs: 0, sysRoot: sys }));
      src.start();
      const st = await waitStatus(src, (x) => x.state === 'open');
      expect(st.serialNumber).toBe('1234560');
      await src.stop(); // the port is locked while open
      const plain = track(new SerialSource({ path: pair.a, silenceTimeoutMs: 0, sysRoot: join(sys, 'none') }));
      plain.start();
      expect((await waitStatus(plain, (x) => x.state === 'open')).serialNumber).toBeUndefined();
    } finally {
      rmSync(sys, { recursive: true, force: true });
    }
  });

  it('learns the USB serial number behind an explicit --port path from the port list off Linux', async () => {
    const pair = await openPtyPair();
    const src = track(
      new SerialSource({
        path: pair.a,
        silenceTimeoutMs: 0,
        platform: 'darwin',
        lister: async () => [{ path: pair.a, vendorId: '16c0', productId: '0483', serialNumber: '7654320' }],
      }),
    );
    src.start();
    const st = await waitStatus(src, (x) => x.state === 'open' && x.serialNumber !== undefined);
    expect(st).toMatchObject({ path: pair.a, serialNumber: '7654320' });
  });

  it('finds the device again by its USB serial number under a new path', async () => {
    const first = await openPtyPair();
    const second = await openPtyPair();
    let listed: RawPortInfo[] = [{ path: first.a, vendorId: '16C0', productId: '0483', serialNumber: '4242' }];
    const src = track(
      new SerialSource({
        serialNumber: '4242',
        silenceTimeoutMs: 0,
        reconnect: { initialMs: 30, maxMs: 100 },
        lister: async () => listed,
      }),
    );
    src.start();
    const opened = await waitStatus(src, (st) => st.state === 'open');
    expect(opened.path).toBe(first.a);
    await first.kill();
    listed = [];
    await waitStatus(src, (st) => st.state === 'waiting');
    const missing = await waitStatus(src, (st) => st.error?.code === 'IMU_ERR_NO_DEVICE');
    expect(missing.error?.message).toContain('ports seen');
    listed = [{ path: second.a, vendorId: '16c0', productId: '0483', serialNumber: '4242' }];
    const back = await waitStatus(src, (st) => st.state === 'open');
    expect(back.path).toBe(second.a);
    expect(back.serialNumber).toBe('4242');
    const dev = await openDevice(second.b);
    const got = collect(src, 2);
    dev.write(Buffer.from('ok'));
    expect((await got).toString()).toBe('ok');
  });

  it('auto-detects a Teensy and reports the ports seen when there is none', async () => {
    const src = track(
      new SerialSource({ reconnect: { initialMs: 20, maxMs: 50 }, lister: async () => [{ path: '/dev/ttyS0' }] }),
    );
    src.start();
    const st = await waitStatus(src, (s) => s.error !== undefined);
    expect(st.state).toBe('waiting');
    expect(st.error?.code).toBe('IMU_ERR_NO_DEVICE');
    expect(st.error?.message).toContain('/dev/ttyS0');
  });

  it('rejects bad options naming the option', () => {
    const bad = (o: ConstructorParameters<typeof SerialSource>[0], option: string): void => {
      try {
        new SerialSource(o);
        expect.unreachable();
      } catch (err) {
        expect(err).toBeInstanceOf(ImuError);
        expect((err as ImuError).code).toBe('IMU_ERR_BAD_OPTION');
        expect((err as ImuError).message).toContain(option);
      }
    };
    bad({ baudRate: 0 }, 'baudRate');
    bad({ path: '' }, 'path');
    bad({ silenceTimeoutMs: -1 }, 'silenceTimeoutMs');
    bad({ reconnect: { initialMs: 100, maxMs: 10 } }, 'reconnect.maxMs');
  });
});
