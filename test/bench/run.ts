/**
 * `npm run bench`: decode throughput, fusion speed per filter, serial→WebSocket latency through a
 * socat pty at 1 kHz, and 100 WebSocket clients at 100 Hz. Prints figures and targets; asserts nothing.
 */
import { spawn, type ChildProcess } from 'node:child_process';
import { promises as fsp } from 'node:fs';
import { WebSocket } from 'ws';
import { FrameDecoderCore } from '../../server/src/protocol/frame-decoder.js';
import { DeviceSession } from '../../server/src/pipeline/device-session.js';
import { readTrial } from '../../server/src/dataset/trial-reader.js';
import { synthDump } from '../../server/src/dataset/synth-dump.js';
import { createFilter, listFilters } from '../../server/src/fusion/filter-registry.js';
import type { Vec3 } from '../../server/src/math/vec3.js';
import { openPtyPair } from '../helpers/pty.js';
import { infoBytes, sampleBytes } from './device-frames.js';

const TRIAL = 'data/broad/21_undisturbed_fast_combined.csv.gz';
const line = (s: string): void => void process.stdout.write(s + '\n');

function benchDecode(): void {
  const dump = synthDump(readTrial(TRIAL));
  const reps = Math.ceil((50 * 1024 * 1024) / dump.length);
  const dec = new FrameDecoderCore();
  let frames = 0;
  const onFrame = (): void => void frames++;
  const chunk = 4096;
  const t0 = process.hrtime.bigint();
  for (let r = 0; r < reps; r++) for (let i = 0; i < dump.length; i += chunk) dec.push(dump.subarray(i, i + chunk), onFrame);
  const s = Number(process.hrtime.bigint() - t0) / 1e9;
  const mb = (reps * dump.length) / 1e6;
  line(`decode: ${(mb / s).toFixed(1)} MB/s (${frames} frames, ${mb.toFixed(0)} MB in 4 KiB chunks; target ≥ 50)`);
  let samples = 0;
  const session = new DeviceSession({ sample: () => void samples++, info: () => undefined, log: () => undefined, reset: () => undefined, text: () => undefined, kind: () => undefined });
  const t1 = process.hrtime.bigint();
  for (let r = 0; r < reps; r++) for (let i = 0; i < dump.length; i += chunk) session.push(dump.subarray(i, i + chunk));
  const s1 = Number(process.hrtime.bigint() - t1) / 1e9;
  line(`decode + detect + SI conversion (DeviceSession): ${(mb / s1).toFixed(1)} MB/s, ${(samples / s1 / 1e6).toFixed(2)} M samples/s`);
}

function benchFusion(): void {
  const trial = readTrial(TRIAL);
  const n = trial.length;
  const g: Vec3 = [0, 0, 0], a: Vec3 = [0, 0, 0], m: Vec3 = [0, 0, 0];
  line('fusion (updates/s, ns/update; target vqf ≥ 1.5 M/s):');
  for (const info of listFilters()) {
    const f = createFilter(info.name);
    const run = (count: number): number => {
      const t0 = process.hrtime.bigint();
      for (let k = 0; k < count; k++) {
        const i = k % n;
        g[0] = trial.gyr[3 * i]; g[1] = trial.gyr[3 * i + 1]; g[2] = trial.gyr[3 * i + 2];
        a[0] = trial.acc[3 * i]; a[1] = trial.acc[3 * i + 1]; a[2] = trial.acc[3 * i + 2];
        m[0] = trial.mag[3 * i]; m[1] = trial.mag[3 * i + 1]; m[2] = trial.mag[3 * i + 2];
        f.update(g, a, i % 3 === 0 ? m : null, 0.0035);
      }
      return Number(process.hrtime.bigint() - t0);
    };
    run(50_000);
    const count = 1_000_000;
    const ns = run(count);
    line(`  ${info.name.padEnd(14)} ${((count / ns) * 1e3).toFixed(2).padStart(6)} M/s  ${(ns / count).toFixed(0).padStart(5)} ns/update`);
  }
}

async function startChild(args: string[]): Promise<{ child: ChildProcess; url: string }> {
  const child = spawn(process.execPath, ['--import', 'tsx', 'test/bench/bridge-child.ts', ...args], { stdio: ['pipe', 'pipe', 'inherit'] });
  const url = await new Promise<string>((res, rej) => {
    let out = '';
    child.stdout!.setEncoding('utf8');
    child.stdout!.on('data', (d: string) => {
      out += d;
      const mm = /URL (\S+)/.exec(out);
      if (mm) res(mm[1]);
    });
    child.once('exit', (c) => rej(new Error(`bridge exited ${c}`)));
  });
  return { child, url };
}

function stopChild(child: ChildProcess): Promise<void> {
  return new Promise((res) => {
    child.once('exit', () => res());
    child.kill('SIGTERM');
  });
}

function connect(url: string): Promise<WebSocket> {
  const ws = new WebSocket(url.replace(/^http/, 'ws') + 'ws', { origin: url.replace(/\/$/, '') });
  return new Promise((res, rej) => {
    ws.once('open', () => res(ws));
    ws.once('error', rej);
  });
}

function pct(sorted: number[], p: number): number {
  return sorted[Math.min(sorted.length - 1, Math.floor((p / 100) * sorted.length))];
}

async function benchLatency(seconds = 5): Promise<void> {
  const pair = await openPtyPair();
  const { child, url } = await startChild(['serial', pair.a]);
  const fh = await fsp.open(pair.b, 'w');
  await fh.write(infoBytes());
  const ws = await connect(url);
  const sentAt = new Map<number, bigint>();
  const lat: number[] = [];
  ws.on('message', (d) => {
    const now = process.hrtime.bigint();
    const m = JSON.parse(String(d)) as { type: string; seq?: number };
    if (m.type !== 'orientation') return;
    const t = sentAt.get(m.seq!);
    if (t !== undefined) {
      lat.push(Number(now - t) / 1e6);
      sentAt.delete(m.seq!);
    }
  });
  const total = seconds * 1000;
  const t0 = process.hrtime.bigint();
  let i = 0;
  while (i < total) {
    const due = Number(process.hrtime.bigint() - t0) / 1e6;
    while (i < total && i <= due) {
      // Warm-up: the first 500 samples are not measured.
      const b = sampleBytes(i);
      if (i >= 500) sentAt.set(i & 0xffff, process.hrtime.bigint());
      await fh.write(b);
      i++;
    }
    await new Promise((r) => setImmediate(r));
  }
  await new Promise((r) => setTimeout(r, 200));
  ws.close();
  await fh.close();
  await stopChild(child);
  await pair.kill();
  lat.sort((x, y) => x - y);
  const expected = total - 500;
  line(`serial→ws latency @1 kHz via socat pty: p50 ${pct(lat, 50).toFixed(2)} ms, p99 ${pct(lat, 99).toFixed(2)} ms, max ${lat[lat.length - 1].toFixed(2)} ms (${lat.length}/${expected} samples received; target p99 ≤ 5 ms)`);
}

async function benchFanout(clients = 100, seconds = 5): Promise<void> {
  const { child, url } = await startChild(['synthetic', '100']);
  const sockets = await Promise.all(Array.from({ length: clients }, () => connect(url)));
  let newest = -1;
  let maxLag = 0;
  let outOfOrder = 0;
  let received = 0;
  const last = new Array<number>(clients).fill(-1);
  let measuring = false;
  sockets.forEach((ws, k) => {
    ws.on('message', (d) => {
      const m = JSON.parse(String(d)) as { type: string; seq?: number };
      if (m.type !== 'orientation') return;
      const s = m.seq!;
      if (last[k] >= 0 && ((s - last[k]) & 0xffff) > 0x8000) outOfOrder++;
      last[k] = s;
      if (newest < 0 || ((s - newest) & 0xffff) < 0x8000) newest = s;
      if (measuring) {
        received++;
        maxLag = Math.max(maxLag, (newest - s) & 0xffff);
      }
    });
  });
  await new Promise((r) => setTimeout(r, 500));
  measuring = true;
  await new Promise((r) => setTimeout(r, seconds * 1000));
  measuring = false;
  for (const ws of sockets) ws.close();
  await stopChild(child);
  line(`fan-out: ${clients} clients @100 Hz for ${seconds} s: ${received} messages (${(received / seconds / clients).toFixed(1)}/s per client), out of order ${outOfOrder}, max lag ${maxLag} frames`);
}

benchDecode();
benchFusion();
await benchLatency();
await benchFanout();
