/**
 * The bridge's device link against the virtual Teensy (the firmware's own sketch and core behind a
 * real pty, read by the real serialport): the handshake on open, a rate change with its ack and
 * info frame, stop/start, and the bench faults as the bridge sees them (INT silent → polling in
 * the info frame, an MPU reset mid-stream → a seq gap, the configuration re-applied, no reset of
 * the board; a bus held low at boot → set-up after the bus clear).
 */
import { describe, expect, it, onTestFinished } from 'vitest';
import { Pipeline, type MessageSink } from '../../server/src/pipeline/pipeline.js';
import { SerialSource } from '../../server/src/sources/serial-source.js';
import { infoIntPolling, STATUS_STREAMING } from '../../server/src/protocol/frames.js';
import type { StatusMessage } from '../../server/src/contract/ws-messages.js';
import { openVirtualTeensy } from '../helpers/virtual-teensy.js';

class Sink implements MessageSink {
  clientCount = 1;
  droppedMessages = 0;
  orientations = 0;
  logs: Array<{ level: string; message: string; code?: string }> = [];
  broadcastDroppable(m: object): void {
    if ((m as { type: string }).type === 'orientation') this.orientations++;
  }
  broadcast(m: object): void {
    const x = m as { type: string; level: string; message: string; code?: string };
    if (x.type === 'log') this.logs.push({ level: x.level, message: x.message, code: x.code });
  }
}

async function until<T>(what: string, f: () => T | undefined | null | false, timeoutMs = 10_000): Promise<T> {
  const deadline = Date.now() + timeoutMs;
  for (;;) {
    const v = f();
    if (v) return v;
    if (Date.now() > deadline) throw new Error(`timed out waiting for ${what}`);
    await new Promise((r) => setTimeout(r, 20));
  }
}

async function bridgeTo(faults: string[] = []): Promise<{ p: Pipeline; sink: Sink; st: () => StatusMessage }> {
  const board = await openVirtualTeensy({ faults });
  const p = new Pipeline(new SerialSource({ path: board.path, silenceTimeoutMs: 0 }), { startupBias: false });
  const sink = new Sink();
  p.start(sink);
  onTestFinished(() => p.stop());
  return { p, sink, st: () => p.status() };
}

describe('device link against the virtual Teensy', () => {
  it('handshake on open: ready with the firmware version and set-up; a rate change is acked and in effect; stop and start', async () => {
    const { p, sink, st } = await bridgeTo();
    const s = await until('link ready', () => st().link.state === 'ready' && st());
    expect(s.link).toMatchObject({ protocol: 1, infoRequests: 1 });
    expect(s.device).toMatchObject({ protocol: 1, whoAmI: 0x71, magWia: 0x48, gyroFsDps: 2000, accelFsG: 16 });
    await until('orientation', () => sink.orientations > 100);

    const r = (await p.command({ cmd: 'setRate', rateHz: 200 })) as { ack: { cmd: string; status: string }; info: { rateHz: number } };
    expect(r.ack).toMatchObject({ cmd: 'SET_RATE', status: 'ok' });
    expect(r.info.rateHz).toBe(200);
    expect(st().device?.rateHz).toBe(200);
    const ranges = (await p.command({ cmd: 'setRanges', gyroFsDps: 1000, accelFsG: 8 })) as { info: { gyroFsDps: number; accelFsG: number } };
    expect(ranges.info).toMatchObject({ gyroFsDps: 1000, accelFsG: 8 });

    const stopped = (await p.command({ cmd: 'deviceStop' })) as { info: { status: number } };
    expect(stopped.info.status & STATUS_STREAMING).toBe(0);
    const before = p.samples;
    await new Promise((r) => setTimeout(r, 300));
    expect(p.samples - before).toBeLessThanOrEqual(2);
    const started = (await p.command({ cmd: 'deviceStart' })) as { info: { status: number } };
    expect(started.info.status & STATUS_STREAMING).toBe(STATUS_STREAMING);
    await until('samples again', () => p.samples > before + 50);
    expect(st().counters).toMatchObject({ duplicates: 0, unsupported: 0, noInfo: 0 });
    expect(sink.logs.filter((l) => l.level === 'error')).toEqual([]);
  }, 30_000);

  it('INT never firing: the board polls, says so in its info frame, and the bridge gets samples', async () => {
    const { p, st } = await bridgeTo(['int-silent']);
    await until('link ready', () => st().link.state === 'ready');
    await until('polling reported', () => {
      const d = st().device;
      return d !== null && infoIntPolling(d);
    });
    await until('samples', () => p.samples > 200);
  }, 30_000);

  it('an MPU reset mid-stream: the board re-applies the configuration; the bridge sees a gap, not a device reset', async () => {
    const { p, st } = await bridgeTo(['mpu-reset-at=1']);
    await until('link ready', () => st().link.state === 'ready');
    await until('past the reset', () => p.samples > 2500, 20_000);
    const c = st().counters;
    expect(c.resets).toBe(0);
    expect(c.lost + c.overrunFlags + c.i2cErrors).toBeGreaterThan(0);
    expect(st().device).toMatchObject({ gyroFsDps: 2000, accelFsG: 16 });
  }, 40_000);

  it('a bus held low at boot: cleared, set up, streaming', async () => {
    const { p, st } = await bridgeTo(['bus-stuck=5']);
    await until('link ready', () => st().link.state === 'ready');
    await until('samples', () => p.samples > 200);
    expect(st().device).toMatchObject({ whoAmI: 0x71 });
  }, 30_000);
});
