import { describe, it, expect } from 'vitest';
import { EventEmitter } from 'node:events';
import { DeviceLink, MAX_PENDING } from '../../server/src/pipeline/device-link.js';
import { FrameDecoderCore } from '../../server/src/protocol/frame-decoder.js';
import { parseCommandPayload, CMD_REQUEST_INFO, CMD_SET_RATE, type HostCommand } from '../../server/src/protocol/frames.js';
import type { ByteSource, SourceKind, SourceStatus } from '../../server/src/sources/byte-source.js';
import { makeInfo } from '../protocol/make-frames.js';
import { FakeTimers } from '../helpers/fake-timers.js';

/** A source that records the commands written to it (decoded as the device would). */
class CommandSink extends EventEmitter implements ByteSource {
  st: SourceStatus;
  accept = true;
  readonly commands: HostCommand[] = [];
  private readonly dec = new FrameDecoderCore<HostCommand>({ parse: parseCommandPayload });
  constructor(readonly kind: SourceKind = 'serial') {
    super();
    this.st = { kind, name: 'test', state: 'open', reconnects: 0 };
  }
  start(): void {}
  async stop(): Promise<void> {}
  write(data: Buffer): boolean {
    if (!this.accept) return false;
    this.dec.push(data, (c) => this.commands.push(c));
    return true;
  }
  status(): SourceStatus {
    return this.st;
  }
}

function setup(kind: SourceKind = 'serial') {
  const src = new CommandSink(kind);
  const timers = new FakeTimers();
  const logs: Array<{ level: string; code?: string }> = [];
  const link = new DeviceLink(src, { log: (level, _m, code) => logs.push({ level, code }), changed: () => undefined }, { timers });
  return { src, timers, logs, link };
}

describe('DeviceLink', () => {
  it('asks for the info frame on every open, repeats the request while none comes, then says so', () => {
    const { src, timers, logs, link } = setup();
    link.opened();
    expect(src.commands).toEqual([{ kind: 'request_info' }]);
    expect(link.status()).toMatchObject({ state: 'handshake', info_requests: 1 });
    timers.advance(250 + 500 + 1000);
    expect(src.commands).toHaveLength(4);
    timers.advance(1999);
    expect(link.status().state).toBe('handshake');
    timers.advance(1);
    expect(link.status()).toMatchObject({ state: 'no_reply', error: { code: 'IMU_ERR_DEVICE_NO_REPLY' } });
    expect(logs.map((l) => l.code)).toContain('IMU_ERR_DEVICE_NO_REPLY');
    // The periodic info frame still makes the link ready; a reopen starts over.
    link.info(makeInfo());
    expect(link.status()).toMatchObject({ state: 'ready', protocol: 1 });
    link.closed();
    link.opened();
    expect(src.commands).toHaveLength(5);
    link.ack({ kind: 'ack', cmd: CMD_REQUEST_INFO, status: 0, detail: 0 });
    link.info(makeInfo());
    expect(link.status()).toMatchObject({ state: 'ready', pending: 0, last_ack: { cmd: 'REQUEST_INFO', status: 'ok' } });
    expect(timers.pending).toBe(0);
  });

  it('resolves a command with its ack and the info frame that follows', async () => {
    const { src, link } = setup();
    link.opened();
    link.info(makeInfo());
    const p = link.send({ kind: 'set_rate', rateHz: 200 });
    expect(src.commands.at(-1)).toEqual({ kind: 'set_rate', rateHz: 200 });
    link.ack({ kind: 'ack', cmd: CMD_SET_RATE, status: 0, detail: 0 });
    link.info(makeInfo({ rateHz: 200 }));
    const r = await p;
    expect(r.ack).toMatchObject({ cmd: 'SET_RATE', status: 'ok' });
    expect(r.info).toMatchObject({ rateHz: 200 });
  });

  it('rejects with stable codes: refused, no reply, cannot send, replay, text firmware, unknown protocol, too many', async () => {
    const { src, timers, link } = setup();
    link.opened();
    link.info(makeInfo());
    const refused = link.send({ kind: 'set_rate', rateHz: 3 });
    link.ack({ kind: 'ack', cmd: CMD_SET_RATE, status: 1, detail: 0 });
    await expect(refused).rejects.toMatchObject({ code: 'IMU_ERR_DEVICE_REFUSED', message: expect.stringContaining('bad argument') });
    const silent = link.send({ kind: 'stop' });
    timers.advance(1000);
    await expect(silent).rejects.toMatchObject({ code: 'IMU_ERR_DEVICE_NO_REPLY' });
    src.accept = false;
    await expect(link.send({ kind: 'start' })).rejects.toMatchObject({ code: 'IMU_ERR_DEVICE_WRITE', message: expect.stringContaining('write queue is full') });
    src.accept = true;
    const waiting = Array.from({ length: MAX_PENDING }, () => link.send({ kind: 'start' }).catch((e: { code: string }) => e.code));
    await expect(link.send({ kind: 'start' })).rejects.toMatchObject({ code: 'IMU_ERR_DEVICE_WRITE' });
    link.closed();
    expect(await Promise.all(waiting)).toEqual(Array(MAX_PENDING).fill('IMU_ERR_DEVICE_WRITE'));
    link.opened();
    link.unsupported({ kind: 'info_unknown', protocol: 2, fw: [2, 0, 0], length: 24 });
    expect(link.status()).toMatchObject({ state: 'unsupported', protocol: 2, error: { code: 'IMU_ERR_PROTOCOL_VERSION' } });
    await expect(link.send({ kind: 'start' })).rejects.toMatchObject({ code: 'IMU_ERR_PROTOCOL_VERSION' });
    link.streamKind('text');
    await expect(link.send({ kind: 'start' })).rejects.toMatchObject({ code: 'IMU_ERR_DEVICE_WRITE', message: expect.stringContaining('course text firmware') });

    const replay = setup('replay');
    replay.link.opened();
    expect(replay.src.commands).toEqual([]);
    await expect(replay.link.send({ kind: 'stop' })).rejects.toMatchObject({ code: 'IMU_ERR_DEVICE_WRITE', message: expect.stringContaining('replay') });
  });

  it('validates its options', () => {
    const src = new CommandSink();
    expect(() => new DeviceLink(src, { log: () => undefined, changed: () => undefined }, { replyTimeoutMs: 0 })).toThrow(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION' }));
  });
});
