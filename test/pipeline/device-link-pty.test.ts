/**
 * The host honours what the device says, end to end: the real serialport reads a socat pty, the
 * frames come from the firmware itself (the virtual Teensy, or the core's encoders playing a
 * script where no board reaches the case in a test's time). An unknown protocol version (console
 * and status say so, nothing is converted), every frame arriving twice (one estimate per sample,
 * in `serve`'s pipeline and in `fuse`), samples flagged I2C_ERROR (not integrated, counted) and
 * the seq wrap at 65535 (no false reset; a real reset just before it still seen).
 */
import { spawnSync } from 'node:child_process';
import { mkdtempSync, writeFileSync, readFileSync } from 'node:fs';
import { promises as fsp } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { beforeAll, describe, expect, it, onTestFinished } from 'vitest';
import { Pipeline, type MessageSink } from '../../server/src/pipeline/pipeline.js';
import { SerialSource } from '../../server/src/sources/serial-source.js';
import type { StatusMessage } from '../../server/src/contract/ws-messages.js';
import { FLAG_OVERRUN } from '../../server/src/protocol/frames.js';
import { openPtyPair } from '../helpers/pty.js';
import { openVirtualTeensy } from '../helpers/virtual-teensy.js';
import { openDoublingRelay } from '../helpers/frame-relay.js';
import { buildFrameScript, infoLine, sampleLine, scriptFrames } from '../helpers/frame-script.js';
import { startServe } from '../reliability/serve-process.js';
import { connectProbe, sourceIs } from '../reliability/ws-probe.js';

const BIN = resolve(import.meta.dirname, '..', '..', 'bin', 'imu-bridge.js');

class Sink implements MessageSink {
  clientCount = 1;
  droppedMessages = 0;
  seqs: number[] = [];
  logs: Array<{ level: string; message: string; code?: string }> = [];
  broadcastDroppable(m: object): void {
    const x = m as { type: string; seq: number };
    if (x.type === 'orientation') this.seqs.push(x.seq);
  }
  broadcast(m: object): void {
    const x = m as { type: string; level: string; message: string; code?: string };
    if (x.type === 'log') this.logs.push({ level: x.level, message: x.message, code: x.code });
  }
}

async function until<T>(what: string, f: () => T | undefined | null | false, timeoutMs = 15_000): Promise<T> {
  const deadline = Date.now() + timeoutMs;
  for (;;) {
    const v = f();
    if (v) return v;
    if (Date.now() > deadline) throw new Error(`timed out waiting for ${what}`);
    await new Promise((r) => setTimeout(r, 20));
  }
}

/** A pipeline on the real serialport at `path`, started; stopped at the end of the test. */
async function bridgeAt(path: string): Promise<{ p: Pipeline; sink: Sink; st: () => StatusMessage }> {
  const source = new SerialSource({ path, silenceTimeoutMs: 0 });
  const p = new Pipeline(source, { startupBias: false, recordDir: mkdtempSync(join(tmpdir(), 'imu-link-rec-')) });
  const sink = new Sink();
  const opened = new Promise<void>((res) => source.on('status', (s: { state: string }) => s.state === 'open' && res()));
  p.start(sink);
  onTestFinished(() => p.stop());
  await opened;
  return { p, sink, st: () => p.status() };
}

/** Writes `bytes` into the device end of a pty, asynchronously (a blocking write would stall the reader in this process). */
async function play(path: string, bytes: Buffer): Promise<void> {
  const fh = await fsp.open(path, 'w');
  try {
    for (let i = 0; i < bytes.length; i += 512) await fh.write(bytes, i, Math.min(512, bytes.length - i));
  } finally {
    await fh.close();
  }
}

/** A bridge on a fresh pty pair, and the scripted frames played into its device end. */
async function playToBridge(lines: string[]): Promise<Awaited<ReturnType<typeof bridgeAt>>> {
  const pair = await openPtyPair();
  const b = await bridgeAt(pair.a);
  await play(pair.b, scriptFrames(lines));
  return b;
}

/** Orientation seq steps (mod 65536) other than +1, as [from, to] pairs. */
function seqBreaks(seqs: number[]): Array<[number, number]> {
  const out: Array<[number, number]> = [];
  for (let i = 1; i < seqs.length; i++) if (((seqs[i] - seqs[i - 1]) & 0xffff) !== 1) out.push([seqs[i - 1], seqs[i]]);
  return out;
}

/** `imu-bridge fuse DUMP`: its stdout lines and the number of estimate rows written. */
function fuse(dump: Buffer): { stdout: string; rows: number } {
  const dir = mkdtempSync(join(tmpdir(), 'imu-fuse-'));
  writeFileSync(join(dir, 'in.dump'), dump);
  const r = spawnSync(process.execPath, [BIN, 'fuse', join(dir, 'in.dump'), '--out', join(dir, 'est.csv')], { encoding: 'utf8' });
  expect(r.status, r.stderr).toBe(0);
  const rows = readFileSync(join(dir, 'est.csv'), 'utf8').trim().split('\n').length - 1;
  return { stdout: r.stdout, rows };
}

beforeAll(() => buildFrameScript());

describe('device link end to end on a pty', () => {
  it('an unknown protocol version: a clear error on the console and in status, no sample converted, until a known info frame', async () => {
    const pair = await openPtyPair();
    const serve = await startServe(['--port', pair.a]);
    const probe = await connectProbe(serve.wsUrl, serve.origin);
    await probe.waitFor(sourceIs('open'), 'source open');
    // A board of a newer firmware: protocol 2, samples in a layout this bridge must not guess.
    const v2 = [infoLine({ protocol: 2, fw: [2, 0, 0] })];
    for (let s = 0; s < 400; s++) v2.push(sampleLine({ seq: s, tUs: 1000 * s }));
    await play(pair.b, scriptFrames(v2));
    const st = (await probe.waitFor(
      (m) => m.type === 'status' && (m as unknown as StatusMessage).counters.unsupported === 400,
      'the 400 samples counted as unsupported',
    )) as unknown as StatusMessage;
    expect(st.link).toMatchObject({ state: 'unsupported', protocol: 2, error: { code: 'IMU_ERR_PROTOCOL_VERSION' } });
    expect(st.link.error?.message).toMatch(/protocol 2 \(firmware 2\.0\.0\).*knows 1/);
    expect(st.link.unsupportedDevice).toEqual({ protocol: 2, fw: [2, 0, 0] });
    expect(st.device).toBeNull();
    expect(probe.orientations()).toEqual([]);
    expect(serve.output()).toMatch(/ error +device speaks protocol 2 \(firmware 2\.0\.0\); this bridge knows protocol 1: no sample is converted.*\[IMU_ERR_PROTOCOL_VERSION\]/);
    const log = probe.messages.map((m) => m.msg).find((m) => m.type === 'log' && m.code === 'IMU_ERR_PROTOCOL_VERSION');
    expect(log).toMatchObject({ level: 'error' });
    // The device command is refused with the same code, not sent into a protocol it may not share.
    const refused = await probe.command('setRate', { rateHz: 200 });
    expect(refused).toMatchObject({ ok: false, error: { code: 'IMU_ERR_PROTOCOL_VERSION' } });

    // The board is flashed with protocol-1 firmware: its info frame makes samples convert again.
    const v1 = [infoLine({ protocol: 1 })];
    for (let s = 0; s < 200; s++) v1.push(sampleLine({ seq: 1000 + s, tUs: 2_000_000 + 1000 * s }));
    await play(pair.b, scriptFrames(v1));
    await probe.waitFor((m) => m.type === 'status' && (m as unknown as StatusMessage).link.state === 'ready', 'link ready after the protocol-1 info frame');
    await until('orientation from protocol-1 samples', () => probe.orientations().length > 0);
    expect(probe.orientations().every((o) => o.seq >= 1000)).toBe(true);
  }, 40_000);

  it('every frame arriving twice (the virtual Teensy behind a doubling link): one estimate per sample in the pipeline and in fuse, duplicates counted', async () => {
    const board = await openVirtualTeensy();
    const relay = await openDoublingRelay(board.path);
    const { p, sink, st } = await bridgeAt(relay.path);
    await until('link ready', () => st().link.state === 'ready');
    // Acks and info frames arrive twice too: the command still gets exactly one answer.
    const r = (await p.command({ cmd: 'setRate', rateHz: 500 })) as { ack: { status: string }; info: { rateHz: number } };
    expect(r).toMatchObject({ ack: { status: 'ok' }, info: { rateHz: 500 } });
    await until('samples', () => p.samples > 1500);
    relay.pause();
    await board.stop();
    const bytes = relay.bytes();
    await until('every relayed byte read', () => st().counters.bytes === bytes.length);
    const c = st().counters;
    expect(c.resets).toBe(0);
    expect(c.crcErrors + c.resyncs + c.badFrames).toBe(0);
    expect(c.duplicates).toBe(c.samples); // every sample frame came twice; the second of each was dropped
    expect(new Set(sink.seqs).size).toBe(sink.seqs.length); // never two estimates for one seq
    expect(sink.seqs.length).toBe(p.samples);
    expect(p.samples).toBe(c.samples - c.noInfo - c.unsupported - c.i2cErrors);
    // Losses the board itself reports (a loaded host) are seq gaps, never a repeat.
    const gaps = seqBreaks(sink.seqs).reduce((n, [a, b]) => n + ((b - a) & 0xffff) - 1, 0);
    expect(gaps).toBe(c.lost);

    // The same doubled stream as a dump: fuse writes one row per sample and says what it dropped.
    const f = fuse(bytes);
    expect(f.rows).toBe(p.samples);
    expect(f.stdout).toContain(`dump: ${c.samples} sample frames; duplicates ${c.samples}, lost ${c.lost}, resets 0`);
  }, 60_000);

  it('samples the device flags I2C_ERROR (the virtual Teensy with NACKs on the bus): not integrated, counted in status and in fuse', async () => {
    // After set-up (a NACK during it would fail the set-up, which is retried), 15 glitches 50 ms apart.
    const board = await openVirtualTeensy({ faults: Array.from({ length: 15 }, (_, k) => `nack-at=${(1 + 0.05 * k).toFixed(2)}`) });
    const { p, sink, st } = await bridgeAt(board.path);
    await until('link ready', () => st().link.state === 'ready');
    const path = await p.recorder.start('nack.dump');
    await until('ten flagged samples', () => st().counters.i2cErrors >= 10, 20_000);
    await p.recorder.stop();
    const c = st().counters;
    // Each flagged sample is missing from the estimates: their seq holes are the flagged ones plus the losses.
    const holes = seqBreaks(sink.seqs).reduce((n, [a, b]) => n + ((b - a) & 0xffff) - 1, 0);
    expect(holes).toBe(c.lost + c.i2cErrors);
    expect(sink.seqs.length).toBe(p.samples);
    expect(c.resets).toBe(0);
    // The device counts every failed transfer (a few hit reads that are not a sample's).
    const device = await until('an info frame counting the errors', () => (st().device?.i2cErrors ?? 0) >= 10 && st().device);
    expect(device.i2cErrors).toBeGreaterThanOrEqual(10);
    const f = fuse(readFileSync(path));
    expect(f.stdout).toMatch(/i2c_errors [1-9]\d*/);
    const flagged = Number(/i2c_errors (\d+)/.exec(f.stdout)![1]);
    expect(f.rows).toBe(Number(/dump: (\d+) sample frames/.exec(f.stdout)![1]) - flagged - Number(/no_info (\d+)/.exec(f.stdout)![1]));
  }, 60_000);

  it('seq crossing 65535 → 0 (t_us crossing 2^32 with it): no false reset, no loss', async () => {
    const t0 = 0x100000000 - 300_000; // micros() wraps 0.3 s in
    const lines = [infoLine()];
    for (let k = 0; k < 1036; k++) lines.push(sampleLine({ seq: 65_000 + k, tUs: t0 + 1000 * k }));
    const { p, sink, st } = await playToBridge(lines);
    await until('every sample', () => p.samples === 1036);
    expect(st().counters).toMatchObject({ resets: 0, lost: 0, duplicates: 0, samples: 1036 });
    expect(seqBreaks(sink.seqs)).toEqual([]);
    expect(sink.seqs.at(-1)).toBe(499);
    expect(st().rateHz).toBeGreaterThan(990);
    expect(sink.logs.filter((l) => l.code === 'IMU_ERR_DEVICE_RESET')).toEqual([]);
  }, 30_000);

  it('12 samples lost on the device across the wrap (65530 → 7, OVERRUN): a loss of 12, not a reset', async () => {
    const lines = [infoLine()];
    for (let seq = 65_000; seq <= 65_530; seq++) lines.push(sampleLine({ seq, tUs: 1000 * (seq - 65_000) }));
    lines.push(sampleLine({ seq: 7, tUs: 1000 * (65_543 - 65_000), flags: FLAG_OVERRUN }));
    for (let seq = 8; seq < 300; seq++) lines.push(sampleLine({ seq, tUs: 1000 * (65_536 + seq - 65_000) }));
    const { p, sink, st } = await playToBridge(lines);
    await until('every sample', () => p.samples === lines.length - 1);
    expect(st().counters).toMatchObject({ resets: 0, lost: 12, overrunFlags: 1, duplicates: 0 });
    expect(seqBreaks(sink.seqs)).toEqual([[65_530, 7]]);
  }, 30_000);

  it('a reset just before the wrap (seq 65400 → 0, device time restarting) is a reset, not 135 lost samples', async () => {
    const lines = [infoLine()];
    for (let seq = 65_200; seq <= 65_400; seq++) lines.push(sampleLine({ seq, tUs: 90_000_000 + 1000 * (seq - 65_200) }));
    // Power-up: the info frame, then seq 0 at a young micros().
    lines.push(infoLine());
    for (let seq = 0; seq < 200; seq++) lines.push(sampleLine({ seq, tUs: 300_000 + 1000 * seq }));
    const { p, st, sink } = await playToBridge(lines);
    await until('every sample', () => p.samples === 401);
    expect(st().counters).toMatchObject({ resets: 1, lost: 0, duplicates: 0 });
    expect(sink.logs.some((l) => l.code === 'IMU_ERR_DEVICE_RESET')).toBe(true);
  }, 30_000);
});
