/**
 * `npm run bench`: trial CSV parsing and `eval` throughput, decode throughput, fusion speed per
 * filter and against the reference C++ VQF (when the `vqf` Python package is installed),
 * serial→WebSocket latency through a socat pty at 1 kHz beside a bare bridge with one core kept
 * busy, 100 WebSocket clients at 100 Hz, the course endpoint's cost per sample, and the page's
 * latency in Chromium with its CPU throttled (page-latency.ts). Prints figures and targets; asserts
 * nothing. Sections by name: `npm run bench -- course` (parse, decode, fusion, vqf, course,
 * latency, fanout, page).
 */
import { spawn, spawnSync, type ChildProcess } from 'node:child_process';
import { promises as fsp, readdirSync, readFileSync, writeFileSync, mkdtempSync } from 'node:fs';
import { gunzipSync } from 'node:zlib';
import { availableParallelism, loadavg, tmpdir } from 'node:os';
import { join } from 'node:path';
import { WebSocket } from 'ws';
import { FrameDecoderCore } from '../../server/src/protocol/frame-decoder.js';
import { DeviceSession } from '../../server/src/pipeline/device-session.js';
import { parseTrial, readTrial, type Trial } from '../../server/src/dataset/trial-reader.js';
import { seriesFromDump, runFilter, type SampleSeries } from '../../server/src/cli/sample-series.js';
import { scoreTrial } from '../../server/src/dataset/broad-metric.js';
import { DEFAULT_FILTER_NAME } from '../../server/src/fusion/filter-registry.js';
import { synthDump, synthDumpChunks } from '../../server/src/dataset/synth-dump.js';
import { createFilter, listFilters } from '../../server/src/fusion/filter-registry.js';
import type { Vec3 } from '../../server/src/math/vec3.js';
import type { Quat } from '../../server/src/math/quat.js';
import type { VqfFilter } from '../../server/src/fusion/vqf-filter.js';
import { openPtyPair } from '../helpers/pty.js';
import { infoBytes, sampleBytes } from './device-frames.js';
import { benchCourseEndpoint } from './course-endpoint.js';
import { benchPageLatency } from './page-latency.js';
import { measureVqfUpdateFresh } from './vqf-update.js';

const TRIAL = 'data/broad/21_undisturbed_fast_combined.csv.gz';
const BROAD = 'data/broad';
const line = (s: string): void => void process.stdout.write(s + '\n');

/** CPU time of `f`, ms (user + system of this process: the figure a loaded machine distorts least). */
function cpuMs(f: () => void): number {
  const c0 = process.cpuUsage();
  f();
  const c = process.cpuUsage(c0);
  return (c.user + c.system) / 1000;
}

/** As readTrial gunzips: one output chunk of the size in the gzip trailer. */
const gunzip = (z: Buffer): Buffer => gunzipSync(z, { chunkSize: z.readUInt32LE(z.length - 4) + 1 });

function benchParse(): void {
  const files = readdirSync(BROAD).filter((f) => f.endsWith('.csv.gz')).sort().map((f) => join(BROAD, f));
  // First, while nothing of eval has run in this thread, so the first trial shows the JIT's warm-up.
  benchEvalStages(files);
  const gz = files.map((f) => readFileSync(f));
  let raw: Buffer[] = [];
  const bytes = (): number => raw.reduce((a, b) => a + b.length, 0);
  let gunzipMs = Infinity, parseMs = Infinity;
  for (let r = 0; r < 3; r++) {
    gunzipMs = Math.min(gunzipMs, cpuMs(() => (raw = gz.map(gunzip))));
    parseMs = Math.min(parseMs, cpuMs(() => raw.forEach((b) => parseTrial(b, 'bench'))));
  }
  const mb = bytes() / 1e6;
  line(`trial CSV: ${files.length} trials, ${mb.toFixed(1)} MB: gunzip ${(mb / (gunzipMs / 1000)).toFixed(0)} MB/s, parse ${(mb / (parseMs / 1000)).toFixed(0)} MB/s (CPU time, best of 3; target: parse ≥ gunzip)`);
  benchEvalEndToEnd(files);
}

/** Where eval's work goes: each stage's CPU time over the trials in this thread, and what of it the first trial took (the JIT's warm-up is in it). */
function benchEvalStages(files: string[]): void {
  const stages = ['read+gunzip', 'parse', 'synth', 'decode', 'filter', 'score'] as const;
  const total = new Map<string, number>(stages.map((s) => [s, 0]));
  const first = new Map<string, number>();
  files.forEach((f, i) => {
    let trial!: Trial, series!: SampleSeries, quats!: Float64Array, raw!: Buffer;
    const times: number[] = [cpuMs(() => void (raw = gunzip(readFileSync(f)))), cpuMs(() => void (trial = parseTrial(raw, f)))];
    // Synthesised as eval does it (4 KiB pieces, which eval decodes as they come); the decode stage reads the whole dump, made untimed.
    times.push(cpuMs(() => synthDumpChunks(trial, {}, { push: () => undefined })));
    const dump = synthDump(trial);
    times.push(
      cpuMs(() => void (series = seriesFromDump(dump))),
      cpuMs(() => void (quats = runFilter(series, { filter: DEFAULT_FILTER_NAME, useMag: true }).quats)),
      cpuMs(() => void scoreTrial(quats, trial, { sixD: false })),
    );
    stages.forEach((s, k) => {
      total.set(s, total.get(s)! + times[k]);
      if (i === 0) first.set(s, times[k]);
    });
  });
  const all = [...total.values()].reduce((a, b) => a + b, 0);
  line(`eval of the ${files.length} trials in one thread, CPU ms per stage (of it the first trial, where the JIT warms up): ${stages.map((s) => `${s} ${total.get(s)!.toFixed(0)} (${first.get(s)!.toFixed(0)})`).join(', ')}; total ${(all / 1000).toFixed(2)} s`);
}

/** `imu-bridge eval` of the trials as a user runs it: a fresh process of the built CLI (one thread per core, the main one and workers), wall time, median of 5. */
function benchEvalEndToEnd(files: string[]): void {
  const runs: number[] = [];
  const load0 = loadavg()[0];
  for (let r = 0; r < 5; r++) {
    const t1 = process.hrtime.bigint();
    const p = spawnSync(process.execPath, ['bin/imu-bridge.js', 'eval', ...files], { encoding: 'utf8' });
    if (p.status !== 0) throw new Error(`eval failed: ${p.stderr}`);
    runs.push(Number(process.hrtime.bigint() - t1) / 1e9);
  }
  const sorted = [...runs].sort((a, b) => a - b);
  line(
    `imu-bridge eval data/broad/*.csv.gz end to end: ${sorted[2].toFixed(2)} s wall (median of 5 fresh processes: ${runs.map((x) => x.toFixed(2)).join(' ')}; ` +
      `${availableParallelism()} cores, load average ${load0.toFixed(1)} before, ${loadavg()[0].toFixed(1)} after; target ≤ 1.5 s on a quiet machine; bin/ runs dist/: npm run build first)`,
  );
}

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

/**
 * TS VQF (default params) against the authors' C++ VQF over the same samples, mag on every sample,
 * like with like: per sample both update and write the 6D and 9D quaternions and the bias sigma
 * into preallocated arrays (the C++ updateBatch also writes delta, bias and flags), both timed in
 * process CPU time, in interleaved rounds (C++, TS, C++, ...) so a load change hits both; the
 * figure is the median of the rounds' ratios.
 */
function benchVqfReference(): void {
  const probe = spawnSync('python3', ['-c', 'import vqf, numpy'], { encoding: 'utf8' });
  if (probe.status !== 0) {
    line('vqf TS vs reference C++: skipped (python3 -c "import vqf" fails; pip install vqf)');
    return;
  }
  const trial = readTrial(TRIAL);
  const n = 1_000_000;
  const ts = 1 / trial.rateHz;
  const rows = new Float64Array(9 * n);
  for (let k = 0; k < n; k++) {
    const i = k % trial.length;
    for (let c = 0; c < 3; c++) {
      rows[9 * k + c] = trial.gyr[3 * i + c];
      rows[9 * k + 3 + c] = trial.acc[3 * i + c];
      rows[9 * k + 6 + c] = trial.mag[3 * i + c];
    }
  }
  const file = join(mkdtempSync(join(tmpdir(), 'imu-bench-vqf-')), 'samples.f64');
  writeFileSync(file, rows);
  const out6 = new Float64Array(4 * n), out9 = new Float64Array(4 * n), outSigma = new Float64Array(n);
  const g: Vec3 = [0, 0, 0], a: Vec3 = [0, 0, 0], m: Vec3 = [0, 0, 0];
  const q6: Quat = [1, 0, 0, 0], q9: Quat = [1, 0, 0, 0];
  const runTs = (): number => {
    const f = createFilter('vqf') as VqfFilter;
    const c0 = process.cpuUsage();
    for (let k = 0; k < n; k++) {
      const o = 9 * k;
      g[0] = rows[o]; g[1] = rows[o + 1]; g[2] = rows[o + 2];
      a[0] = rows[o + 3]; a[1] = rows[o + 4]; a[2] = rows[o + 5];
      m[0] = rows[o + 6]; m[1] = rows[o + 7]; m[2] = rows[o + 8];
      f.update(g, a, m, ts);
      f.getQuat6D(q6);
      f.getQuat(q9);
      out6[4 * k] = q6[0]; out6[4 * k + 1] = q6[1]; out6[4 * k + 2] = q6[2]; out6[4 * k + 3] = q6[3];
      out9[4 * k] = q9[0]; out9[4 * k + 1] = q9[1]; out9[4 * k + 2] = q9[2]; out9[4 * k + 3] = q9[3];
      outSigma[k] = f.getBiasSigma();
    }
    const c = process.cpuUsage(c0);
    return ((c.user + c.system) * 1000) / n;
  };
  runTs(); // warm-up: JIT
  const rounds = 5;
  const tsNs: number[] = [], cppNs: number[] = [];
  for (let r = 0; r < rounds; r++) {
    const py = spawnSync('python3', ['test/bench/vqf_cpp_bench.py', file, String(ts)], { encoding: 'utf8' });
    const cpp = Number(/NS_PER_UPDATE (\S+)/.exec(py.stdout)?.[1]);
    if (!Number.isFinite(cpp)) {
      line(`vqf TS vs reference C++: reference C++ failed: ${py.stderr.trim().split('\n').pop() ?? ''}`);
      return;
    }
    cppNs.push(cpp);
    tsNs.push(runTs());
  }
  const median = (x: number[]): number => [...x].sort((p, q) => p - q)[x.length >> 1];
  const ratio = median(tsNs.map((t, i) => t / cppNs[i]));
  line(`vqf TS vs reference C++ (${n / 1e6} M samples of ${trial.name} at its ${trial.rateHz.toFixed(1)} Hz, mag every sample, process CPU time, ${rounds} interleaved rounds; TS: default params, a JS loop of update + 6D/9D quaternion + bias sigma into arrays; C++: its default params, one updateBatch call over all samples, so Python's call overhead counts once, not per sample, and the 6D/9D quaternion, delta, bias, sigma and flag arrays it allocates and fills count): TS ${median(tsNs).toFixed(0)} ns/update [${tsNs.map((x) => x.toFixed(0)).join(' ')}], C++ updateBatch ${median(cppNs).toFixed(0)} ns/update [${cppNs.map((x) => x.toFixed(0)).join(' ')}], ratio TS/C++ ${ratio.toFixed(2)} (median of rounds; target ≤ 1.0)`);
}

/** Bytes allocated per VqfFilter update (9D and 6D), each the first filter of a fresh process (vqf-update.ts). */
function benchVqfAllocation(): void {
  const r9 = measureVqfUpdateFresh('9D'), r6 = measureVqfUpdateFresh('6D');
  const w = (r: typeof r9): string => `${r.bytesPerUpdate.toFixed(3)} B/update [per window: ${r.windowBytes.join(' ')} B]`;
  line(`vqf allocation (first filter of a fresh process, trial 21, warm; median of five windows of ${r9.measured / 5} updates sampled every 16 B, V8's own one-off allocations land in one or two): 9D ${w(r9)}, 6D ${w(r6)} (target 0)`);
}

const BRIDGES = { ours: 'test/bench/bridge-child.ts', bare: 'test/bench/bare-bridge.ts' } as const;

async function startChild(args: string[], script: string = BRIDGES.ours): Promise<{ child: ChildProcess; url: string }> {
  const child = spawn(process.execPath, ['--import', 'tsx', script, ...args], { stdio: ['pipe', 'pipe', 'inherit'] });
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

/** Latencies (ms) of one run of `bridge` at 1 kHz through a fresh pty, the first 500 samples not measured. */
async function latencyRun(bridge: keyof typeof BRIDGES, seconds: number): Promise<{ lat: number[]; expected: number }> {
  const pair = await openPtyPair();
  const { child, url } = await startChild(['serial', pair.a], BRIDGES[bridge]);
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
  return { lat, expected: total - 500 };
}

/** A child process spinning on one core (as the browser showing the page does on a user's machine). */
function busyCore(): ChildProcess {
  return spawn(process.execPath, ['-e', 'for (;;) {}'], { stdio: 'ignore' });
}

/**
 * Ours and the bare bridge in interleaved runs (ours, bare, bare, ours, ...), so drifting load on
 * a shared machine hits both alike; with one core kept busy unless `busy` is false.
 */
async function benchLatency(rounds = 3, seconds = 4, busy = true): Promise<void> {
  const spinner = busy ? busyCore() : null;
  const all: Record<keyof typeof BRIDGES, number[]> = { ours: [], bare: [] };
  const runP99: Record<keyof typeof BRIDGES, number[]> = { ours: [], bare: [] };
  const got: Record<keyof typeof BRIDGES, [number, number]> = { ours: [0, 0], bare: [0, 0] };
  try {
    for (let r = 0; r < rounds; r++) {
      const order: Array<keyof typeof BRIDGES> = r % 2 === 0 ? ['ours', 'bare'] : ['bare', 'ours'];
      for (const b of order) {
        const { lat, expected } = await latencyRun(b, seconds);
        all[b].push(...lat);
        runP99[b].push(pct([...lat].sort((x, y) => x - y), 99));
        got[b][0] += lat.length;
        got[b][1] += expected;
      }
    }
  } finally {
    spinner?.kill('SIGKILL');
  }
  const stats = (b: keyof typeof BRIDGES): { p50: number; p99: number; max: number } => {
    const l = all[b].sort((x, y) => x - y);
    return { p50: pct(l, 50), p99: pct(l, 99), max: l[l.length - 1] };
  };
  const o = stats('ours');
  const z = stats('bare');
  const fmt = (n: string, s: { p50: number; p99: number; max: number }, g: [number, number]): string =>
    `  ${n.padEnd(5)} p50 ${s.p50.toFixed(2)} ms, p99 ${s.p99.toFixed(2)} ms, max ${s.max.toFixed(2)} ms (${g[0]}/${g[1]} samples received)`;
  line(`serial→ws latency @1 kHz via socat pty, ${rounds}×2 interleaved runs of ${seconds} s${busy ? ', one core kept busy' : ''}:`);
  line(fmt('ours', o, got.ours));
  line(fmt('bare', z, got.bare));
  const med = (x: number[]): number => [...x].sort((p, q) => p - q)[Math.floor(x.length / 2)];
  const runs = (b: keyof typeof BRIDGES): string => runP99[b].map((x) => x.toFixed(2)).join(', ');
  line(`  p99 per run: ours ${runs('ours')} ms; bare ${runs('bare')} ms`);
  line(`  p99 ours/bare ${(o.p99 / z.p99).toFixed(2)} (pooled), ${(med(runP99.ours) / med(runP99.bare)).toFixed(2)} (median run); p50 ours/bare ${(o.p50 / z.p50).toFixed(2)} (target p99 ratio ≤ 1.5; p99 ≤ 5 ms)`);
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

// `npm run bench -- course latency` runs only the named sections; no names, all of them.
const only = process.argv.slice(2);
const want = (name: string): boolean => only.length === 0 || only.includes(name);
if (want('parse')) benchParse();
if (want('decode')) benchDecode();
if (want('fusion')) benchFusion();
if (want('vqf')) {
  benchVqfReference();
  benchVqfAllocation();
}
if (want('course')) await benchCourseEndpoint(line);
if (want('latency')) await benchLatency();
if (want('fanout')) await benchFanout();
if (want('page')) await benchPageLatency(line);
