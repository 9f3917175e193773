/**
 * Unplug / replug and firmware reset through a running `serve --port <pty>` child process, seen by
 * a real WebSocket client.
 */
import { describe, it, expect } from 'vitest';
import { openPtyPair } from '../helpers/pty.js';
import { infoFrame, PtyDevice, sampleBytes } from './pty-device.js';
import { startServe } from './serve-process.js';
import { connectProbe, sourceIs, type WsProbe } from './ws-probe.js';

/** Seqs of the orientation messages received so far. */
function seqs(p: WsProbe): number[] {
  return p.orientations().map((o) => o.seq);
}

function waitSeq(p: WsProbe, seq: number): Promise<unknown> {
  return p.waitFor((m) => m.type === 'orientation' && m.seq === seq, `orientation seq ${seq}`);
}

/** Polls getStatus until the bridge has received `n` bytes. */
async function untilBytes(p: WsProbe, n: number): Promise<void> {
  const t0 = Date.now();
  for (;;) {
    const st = (await p.command('getStatus')).result as { counters: { bytes: number } };
    if (st.counters.bytes >= n) return;
    if (Date.now() - t0 > 5000) throw new Error(`bridge received ${st.counters.bytes} of ${n} bytes`);
    await new Promise((r) => setTimeout(r, 20));
  }
}

const range = (a: number, b: number): number[] => Array.from({ length: b - a }, (_, i) => a + i);

describe('serve --port: unplug and replug', () => {
  it('goes to waiting on unplug without exiting, reopens on replug and delivers every frame written while open', async () => {
    const pair = await openPtyPair();
    const serve = await startServe(['--port', pair.a]);
    const probe = await connectProbe(serve.wsUrl, serve.origin);
    await probe.waitFor(sourceIs('open'), 'source open');
    let dev = await PtyDevice.open(pair.b);
    await dev.samples(0, 300, true);
    await waitSeq(probe, 299);
    // Unplugged in the middle of a frame: the half frame must not cost the first frame after the replug.
    await dev.write(sampleBytes(300).subarray(0, 9));
    await untilBytes(probe, dev.bytes().length);
    await dev.close();
    await pair.kill();
    const waiting = await probe.waitFor(sourceIs('waiting'), 'source waiting');
    const err = (waiting.source as { error?: { code: string } }).error;
    expect(['IMU_ERR_PORT_CLOSED', 'IMU_ERR_PORT_SILENT']).toContain(err?.code);
    await new Promise((r) => setTimeout(r, 300));
    expect(serve.running).toBe(true);

    await pair.restart();
    const open = await probe.waitFor(sourceIs('open'), 'source open again');
    expect((open.source as { reconnects: number }).reconnects).toBe(1);
    expect((open.source as { error?: unknown }).error).toBeUndefined();
    dev = await PtyDevice.open(pair.b);
    // Behind a reopened port may be another board: samples wait (held, not lost) for the info frame
    // that answers the bridge's REQUEST_INFO.
    await dev.samples(300, 600);
    await dev.write(infoFrame());
    await waitSeq(probe, 599);
    await dev.close();
    expect(seqs(probe)).toEqual(range(0, 600));
    const st = (await probe.command('getStatus')).result as { counters: Record<string, number> };
    expect(st.counters.samples).toBe(600);
    expect(st.counters.lost).toBe(0);
    expect(st.counters.held).toBe(300);
    // The frame cut off by the unplug is dropped and counted once.
    expect(st.counters.crcErrors + st.counters.resyncs + st.counters.badFrames).toBe(1);
    expect(serve.running).toBe(true);
  }, 20_000);

  it('counts a firmware reset (seq back to 0 after a new info frame) and keeps streaming orientation', async () => {
    const pair = await openPtyPair();
    const serve = await startServe(['--port', pair.a]);
    const probe = await connectProbe(serve.wsUrl, serve.origin);
    await probe.waitFor(sourceIs('open'), 'source open');
    const dev = await PtyDevice.open(pair.b);
    await dev.samples(0, 400, true);
    await waitSeq(probe, 399);
    const before = probe.orientations().length;
    // The reset device starts its clock over too.
    await dev.samples(0, 200, true, 0);
    await probe.waitFor((m) => m.type === 'orientation' && m.seq === 199 && probe.orientations().length > before + 150, 'orientation after the reset');
    await dev.close();
    const after = seqs(probe).slice(before);
    expect(after).toEqual(range(0, 200));
    const st = (await probe.command('getStatus')).result as { counters: Record<string, number> };
    expect(st.counters.resets).toBe(1);
    expect(st.counters.lost).toBe(0);
    for (const o of probe.orientations()) expect((o.q as number[]).every(Number.isFinite)).toBe(true);
    expect(serve.output()).toContain('IMU_ERR_DEVICE_RESET');
  }, 20_000);
});
