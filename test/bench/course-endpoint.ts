/**
 * Cost of the course endpoint (`serve --course-ws`, server/src/outputs/course-ws.ts), in process:
 * what runs per sample (`update`: copy the newest state, integrate the gyro-only QG), what making
 * the lines costs (QG/EA/QC of mode 2, FLAT of mode 1), and one tick of mode 2 (three lines made
 * and sent) to N real `ws` pages on loopback. Folded into a cost per sample at 1 kHz from the
 * device with the default 100 Hz lines. Prints figures; asserts nothing but that every line arrived.
 */
import { WebSocket } from 'ws';
import { CourseWsServer } from '../../server/src/outputs/course-ws.js';
import { courseEaLine, courseFlatLine, courseQcLine, courseQuatLine } from '../../server/src/outputs/course-lines.js';
import type { OrientationUpdate } from '../../server/src/pipeline/orientation-output.js';
import type { Quat } from '../../server/src/math/quat.js';
import type { Vec3 } from '../../server/src/math/vec3.js';

const ORIGIN = 'http://127.0.0.1:1';
/** Device samples per line tick: a 1 kHz device with the default `--course-rate 100`. */
const SAMPLES_PER_TICK = 10;

/** CPU time of this process since `c0`, µs (user + system: what a loaded machine distorts least). */
function cpuUsSince(c0: NodeJS.CpuUsage): number {
  const c = process.cpuUsage(c0);
  return c.user + c.system;
}

/** CPU nanoseconds per call of `f` over `count` calls, best of 3. */
function nsPer(count: number, f: (k: number) => void): number {
  let best = Infinity;
  for (let r = 0; r < 3; r++) {
    const c0 = process.cpuUsage();
    for (let k = 0; k < count; k++) f(k);
    best = Math.min(best, (cpuUsSince(c0) * 1e3) / count);
  }
  return best;
}

/** A moving sample: a slow turn about a tilted axis, gravity in the sensor frame, 1 kHz. */
function makeUpdate(): { u: OrientationUpdate; step(k: number): void } {
  const q: Quat = [1, 0, 0, 0];
  const rate: Vec3 = [0, 0, 0];
  const acc: Vec3 = [0, 9.81, 0];
  const u: OrientationUpdate = { deviceId: 'simulate:bench', seq: 0, tUs: 0, hostMs: 0, q, rate, acc, dt: 0.001, qOut: q, predictMs: 0 };
  return {
    u,
    step(k: number): void {
      const a = k * 1e-3;
      q[0] = Math.cos(a / 2);
      q[1] = 0.6 * Math.sin(a / 2);
      q[2] = 0.8 * Math.sin(a / 2);
      q[3] = 0;
      rate[0] = 0.6 + 1e-3 * Math.sin(a);
      rate[1] = 0.8;
      rate[2] = -1e-3 * k;
      acc[0] = 9.81 * Math.sin(a);
      acc[2] = 9.81 * Math.cos(a);
      u.seq = k & 0xffff;
    },
  };
}

function pct(sorted: number[], p: number): number {
  return sorted[Math.min(sorted.length - 1, Math.floor((p / 100) * sorted.length))];
}

/**
 * Mode-2 ticks to `clients` pages: CPU µs per tick (mean; the pages read between ticks, outside
 * it) and wall µs per tick (median, p99); throws unless every line arrived.
 */
async function tickCost(clients: number, ticks: number): Promise<{ cpu: number; p50: number; p99: number }> {
  const course = await CourseWsServer.start(
    { port: 0, rateHz: 100, mode: 2, allowOrigins: [ORIGIN] },
    {
      stream: () => 'binary',
      flat: () => ({ gyrDeg: 1, accDeg: 2, compDeg: 3 }),
      log: () => undefined,
      // The bench drives tick() itself.
      setInterval: () => setInterval(() => undefined, 1 << 30),
      clearInterval: (t) => clearInterval(t),
    },
  );
  let received = 0;
  const pages = await Promise.all(
    Array.from({ length: clients }, () => {
      const ws = new WebSocket(`ws://127.0.0.1:${course.port}`, { origin: ORIGIN });
      ws.on('message', () => void received++);
      return new Promise<WebSocket>((res, rej) => {
        ws.once('open', () => res(ws));
        ws.once('error', rej);
      });
    }),
  );
  while (course.clientCount < clients) await new Promise((r) => setTimeout(r, 5));
  const { u, step } = makeUpdate();
  const us: number[] = [];
  const warm = Math.floor(ticks / 10);
  let cpu = 0;
  let k = 0;
  for (let t = 0; t < ticks; t++) {
    for (let s = 0; s < SAMPLES_PER_TICK; s++) {
      step(k++);
      course.update(u);
    }
    const c0 = process.cpuUsage();
    const t0 = process.hrtime.bigint();
    course.tick();
    const wall = Number(process.hrtime.bigint() - t0) / 1e3;
    // The first ticks warm the JIT and the sockets.
    if (t >= warm) {
      cpu += cpuUsSince(c0);
      us.push(wall);
    }
    // Let the pages read, as the 10 ms between ticks would.
    await new Promise((r) => setImmediate(r));
  }
  const expected = 3 * ticks * clients;
  for (let wait = 0; received < expected && wait < 200; wait++) await new Promise((r) => setTimeout(r, 10));
  for (const ws of pages) ws.close();
  const { skipped } = course;
  await course.close();
  if (received !== expected) throw new Error(`course bench: ${received}/${expected} lines arrived (${skipped} skipped)`);
  const sorted = us.sort((a, b) => a - b);
  return { cpu: cpu / (ticks - warm), p50: pct(sorted, 50), p99: pct(sorted, 99) };
}

/** Prints the course endpoint's figures (see the file header) with `line`. */
export async function benchCourseEndpoint(line: (s: string) => void): Promise<void> {
  const { u, step } = makeUpdate();
  const idle = await CourseWsServer.start(
    { port: 0, allowOrigins: [ORIGIN] },
    { stream: () => 'binary', flat: () => ({ gyrDeg: 0, accDeg: 0, compDeg: 0 }), log: () => undefined, setInterval: () => setInterval(() => undefined, 1 << 30), clearInterval: (t) => clearInterval(t) },
  );
  const updateNs = nsPer(1_000_000, (k) => {
    step(k);
    idle.update(u);
  });
  const stepNs = nsPer(1_000_000, step);
  await idle.close();
  const q = u.q;
  const acc = u.acc!;
  const flat = { gyrDeg: -12.3456, accDeg: 45.0001, compDeg: 0.0004 };
  let sink = 0;
  const mode2Ns = nsPer(200_000, (k) => {
    step(k);
    sink += courseQuatLine('QG', q).length + courseEaLine(acc).length + courseQcLine(q).length;
  }) - stepNs;
  const flatNs = nsPer(200_000, (k) => {
    flat.gyrDeg = k * 1e-3;
    sink += courseFlatLine(flat).length;
  });
  if (sink === 0) throw new Error('course bench: no lines made');
  const updNs = Math.max(0, updateNs - stepNs);
  line(`course endpoint (serve --course-ws), in process, CPU time:`);
  line(`  on the sample path, update (newest state + gyro-only QG): ${updNs.toFixed(0)} ns per sample (best of 3)`);
  line(`  making the lines: QG+EA+QC (mode 2) ${mode2Ns.toFixed(0)} ns, FLAT (mode 1) ${flatNs.toFixed(0)} ns (best of 3)`);
  for (const n of [1, 10, 100]) {
    const t = await tickCost(n, n >= 100 ? 300 : 1000);
    // Per device sample at 1 kHz with 100 Hz lines: the update, and a tenth of a tick.
    const perSampleUs = updNs / 1e3 + t.cpu / SAMPLES_PER_TICK;
    line(
      `  mode 2 to ${String(n).padStart(3)} page(s): ${t.cpu.toFixed(1)} µs CPU per tick (${(t.cpu / (3 * n)).toFixed(2)} µs per line sent; wall median ${t.p50.toFixed(1)}, p99 ${t.p99.toFixed(1)} µs); ` +
        `1 kHz device, 100 Hz lines: ${perSampleUs.toFixed(2)} µs per sample = ${(perSampleUs / 10).toFixed(2)} % of a core`,
    );
  }
}
