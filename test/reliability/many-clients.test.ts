/**
 * 100 WebSocket clients on a bridge (own process) with a simulated 100 Hz device for 3 s: every
 * client gets its orientation messages in order and nearly all of them; server memory stays bounded.
 *
 * Lag, defined: every orientation message carries `tHostMs`, the server time its sample left the
 * decoder; seq → tHostMs is the same for all clients. When a message with seq s arrives at a
 * client at time a, the newest seq the server had decoded by then is N(a) = max{seq : tHostMs ≤ a};
 * its lag is N(a) − s frames (0 = the client is up to date). Same machine clock on both sides.
 * Lag is a speed figure: it is printed here and measured alone by `npm run bench`. Beside the
 * rest of the suite this process is starved of CPU for hundreds of ms at a time (all 100 sockets
 * then drain in one burst), so the test asserts what starvation cannot break: order,
 * completeness and bounded memory. Slow-client handling is asserted in test/server/ws-hub.test.ts.
 */
import { describe, it, expect, onTestFinished } from 'vitest';
import { spawn } from 'node:child_process';
import { resolve } from 'node:path';
import { WebSocket } from 'ws';

const REPO = resolve(import.meta.dirname, '..', '..');
const CLIENTS = 100;
const RUN_MS = 3000;

interface Arrival {
  seq: number;
  at: number;
}

describe('100 clients at 100 Hz', () => {
  it('each client receives its messages in order and nearly all of them, with bounded server memory', async () => {
    const child = spawn(process.execPath, ['--import', 'tsx', 'test/bench/bridge-child.ts', 'synthetic', '100'], { cwd: REPO, stdio: ['pipe', 'pipe', 'pipe'] });
    onTestFinished(() => void child.kill('SIGKILL'));
    let out = '';
    child.stdout.setEncoding('utf8');
    child.stdout.on('data', (d: string) => (out += d));
    child.stderr.on('data', (d: Buffer) => (out += d.toString()));
    const until = async (re: RegExp, from: number): Promise<RegExpExecArray> => {
      const t0 = Date.now();
      for (;;) {
        const m = re.exec(out.slice(from));
        if (m) return m;
        if (Date.now() - t0 > 15_000) throw new Error(`no ${re} from the bridge:\n${out}`);
        await new Promise((r) => setTimeout(r, 10));
      }
    };
    const url = (await until(/URL (\S+)/, 0))[1];
    const mem = async (): Promise<{ rss: number; counters: Record<string, number>; clients: number }> => {
      const from = out.length;
      child.stdin.write('mem\n');
      const m = await until(/MEM (\d+) (\{[^\n]*\}) \d+ (\d+) \d+\n/, from);
      return { rss: Number(m[1]), counters: JSON.parse(m[2]) as Record<string, number>, clients: Number(m[3]) };
    };
    const wsUrl = `${url.replace(/^http/, 'ws')}ws`;
    const origin = url.replace(/\/$/, '');
    const arrivals: Arrival[][] = [];
    const hostMs = new Map<number, number>();
    let recording = false;
    const sockets = await Promise.all(
      Array.from({ length: CLIENTS }, (_, k) => {
        const list: Arrival[] = [];
        arrivals.push(list);
        const ws = new WebSocket(wsUrl, { origin, perMessageDeflate: false });
        ws.on('message', (d) => {
          const at = Date.now();
          if (!recording) return;
          const m = JSON.parse(String(d)) as { type: string; seq: number; tHostMs: number };
          if (m.type !== 'orientation') return;
          list.push({ seq: m.seq, at });
          if (k === 0 || !hostMs.has(m.seq)) hostMs.set(m.seq, m.tHostMs);
        });
        return new Promise<WebSocket>((res, rej) => {
          ws.once('open', () => res(ws));
          ws.once('error', rej);
        });
      }),
    );
    onTestFinished(() => sockets.forEach((s) => s.terminate()));
    await new Promise((r) => setTimeout(r, 300));
    const before = await mem();
    expect(before.clients).toBe(CLIENTS);
    recording = true;
    await new Promise((r) => setTimeout(r, RUN_MS));
    // The window ends at the newest sample stamped by now; messages still in flight (a starved
    // process) are waited for, so completeness does not depend on when this process runs.
    const endMs = Date.now();
    const hi = Math.max(...[...hostMs].filter(([, t]) => t <= endMs).map(([seq]) => seq));
    for (let waited = 0; waited < 10_000 && arrivals.some((l) => (l.at(-1)?.seq ?? -1) < hi); waited += 50) {
      await new Promise((r) => setTimeout(r, 50));
    }
    recording = false;
    const after = await mem();

    // seq → tHostMs, sorted by time (a 100 Hz seq does not wrap in 3 s).
    const decoded = [...hostMs.entries()].sort((a, b) => a[1] - b[1] || a[0] - b[0]);
    const newestAt = (at: number): number => {
      let lo = 0, hi = decoded.length - 1, best = -1;
      while (lo <= hi) {
        const mid = (lo + hi) >> 1;
        if (decoded[mid][1] <= at) {
          best = decoded[mid][0];
          lo = mid + 1;
        } else hi = mid - 1;
      }
      return best;
    };
    const lags: number[] = [];
    for (const list of arrivals) {
      for (let i = 0; i < list.length; i++) {
        if (i > 0) expect(list[i].seq).toBeGreaterThan(list[i - 1].seq);
        lags.push(newestAt(list[i].at) - list[i].seq);
      }
    }

    lags.sort((a, b) => a - b);
    const maxLag = lags[lags.length - 1];
    const p99 = lags[Math.floor(0.99 * (lags.length - 1))];
    const mean = lags.reduce((a, b) => a + b, 0) / lags.length;
    const produced = decoded.length;
    // Completeness over the seqs every client could have had: from the first seq all clients saw
    // (the window opens while messages are in flight) to the newest one stamped when it closed.
    const lo = Math.max(...arrivals.map((l) => l[0].seq));
    const inRange = decoded.filter(([seq]) => seq >= lo && seq <= hi).length;
    const minCount = Math.min(...arrivals.map((l) => l.filter((x) => x.seq >= lo && x.seq <= hi).length));
    const growthMb = (after.rss - before.rss) / 2 ** 20;
    console.log(
      `${CLIENTS} clients × ${produced} samples in ${RUN_MS} ms: lag max ${maxLag} / p99 ${p99} / mean ${mean.toFixed(3)} frames, ` +
        `fewest received ${minCount} of ${inRange} in the window, dropped ${after.counters.droppedMessages}, rss ${(before.rss / 2 ** 20).toFixed(0)} → ${(after.rss / 2 ** 20).toFixed(0)} MB`,
    );
    expect(produced).toBeGreaterThan(100);
    expect(inRange).toBeGreaterThan(100);
    // Newest-wins may skip a message for a congested client, but no client loses the stream.
    expect(minCount).toBeGreaterThan(0.9 * inRange);
    expect(growthMb).toBeLessThan(50);
    expect(after.rss).toBeLessThan(400 * 2 ** 20);
  }, 20_000);
});
