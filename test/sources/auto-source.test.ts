/** `serve --auto`'s source: the demo replay while no Teensy is listed, a board plugged in later takes over (real pty, fake clock for the scans and the demo's pace). */
import { SerialPort } from 'serialport';
import { afterEach, describe, expect, it } from 'vitest';
import { AutoSource, type AutoSwitch } from '../../server/src/sources/auto-source.js';
import type { SourceStatus } from '../../server/src/sources/byte-source.js';
import type { RawPortInfo } from '../../server/src/sources/port-info.js';
import { SerialSource } from '../../server/src/sources/serial-source.js';
import { FakeClock, settle } from '../helpers/fake-clock.js';
import { closeAllPtyPairs, openPtyPair } from '../helpers/pty.js';

const DEMO = 'data/replay/broad-02-synth.dump';

async function until(pred: () => boolean, timeoutMs = 5000): Promise<void> {
  const end = Date.now() + timeoutMs;
  while (!pred()) {
    if (Date.now() > end) throw new Error('condition not reached');
    await settle();
  }
}

const cleanups: Array<() => Promise<void>> = [];
afterEach(async () => {
  for (const c of cleanups.splice(0)) await c();
  await closeAllPtyPairs();
});

describe('AutoSource', () => {
  it('plays the demo while no Teensy is listed and hands over to one plugged in later', async () => {
    const clock = new FakeClock();
    let listed: RawPortInfo[] = [{ path: '/dev/ttyS0' }];
    const lists: number[] = [];
    const auto = new AutoSource({
      demoPath: DEMO,
      clock,
      scanMs: 2000,
      lister: async () => {
        lists.push(clock.now());
        return listed;
      },
      openSerial: (t) => new SerialSource({ path: t.path, silenceTimeoutMs: 0, presenceCheckMs: 0 }),
    });
    cleanups.push(() => auto.stop());
    const switches: AutoSwitch[] = [];
    const statuses: SourceStatus[] = [];
    let bytes = 0;
    auto.on('switch', (s: AutoSwitch) => switches.push(s));
    auto.on('status', (s: SourceStatus) => statuses.push(s));
    auto.on('data', (c: Buffer) => (bytes += c.length));
    auto.start();
    await until(() => switches.length === 1 && auto.status().state === 'open');
    expect(switches[0]).toMatchObject({ from: null, to: 'demo', ports: [{ path: '/dev/ttyS0' }] });
    expect(auto.kind).toBe('replay');
    expect(auto.replay).toBeDefined();
    await clock.advanceAsync(1000);
    expect(bytes).toBeGreaterThan(5000); // ~30 bytes a frame at 286 Hz

    // Still nothing at the next look; a Teensy at the one after.
    await clock.advanceAsync(1000);
    expect(lists).toEqual([0, 2000]);
    const pair = await openPtyPair();
    listed = [{ path: '/dev/ttyS0' }, { path: pair.a, vendorId: '16c0', productId: '0483', serialNumber: '4711' }];
    await clock.advanceAsync(2000);
    await until(() => switches.length === 2 && auto.status().state === 'open');
    expect(switches[1]).toMatchObject({ from: 'demo', to: { path: pair.a, serialNumber: '4711', isTeensy: true } });
    expect(auto.kind).toBe('serial');
    expect(auto.replay).toBeUndefined();
    expect(statuses.some((s) => s.kind === 'replay' && s.state === 'closed')).toBe(true);
    expect(auto.status()).toMatchObject({ kind: 'serial', path: pair.a, state: 'open' });

    // The demo has stopped; the board's bytes arrive; no more scans.
    const before = bytes;
    await clock.advanceAsync(5000);
    expect(bytes).toBe(before);
    const dev = new SerialPort({ path: pair.b, baudRate: 115200, autoOpen: false });
    await new Promise<void>((res, rej) => dev.open((e) => (e ? rej(e) : res())));
    cleanups.push(() => new Promise<void>((res) => dev.close(() => res())));
    dev.write(Buffer.from('hello'));
    await until(() => bytes === before + 5);
    expect(lists).toHaveLength(3);
    expect(auto.write(Buffer.from('x'))).toBe(true);
  });

  it('takes a Teensy that is there at start, without playing the demo', async () => {
    const clock = new FakeClock();
    const pair = await openPtyPair();
    const auto = new AutoSource({
      demoPath: DEMO,
      clock,
      lister: async () => [{ path: pair.a, vendorId: '16C0', productId: '0483' }],
      openSerial: (t) => new SerialSource({ path: t.path, silenceTimeoutMs: 0, presenceCheckMs: 0 }),
    });
    cleanups.push(() => auto.stop());
    const switches: AutoSwitch[] = [];
    auto.on('switch', (s: AutoSwitch) => switches.push(s));
    auto.start();
    await until(() => auto.status().state === 'open');
    expect(switches).toEqual([{ from: null, to: expect.objectContaining({ path: pair.a }) }]);
    expect(auto.kind).toBe('serial');
  });

  it('refuses a scan period below 10 ms naming the option', () => {
    expect(() => new AutoSource({ demoPath: DEMO, scanMs: 1 })).toThrow(/scanMs/);
  });
});
