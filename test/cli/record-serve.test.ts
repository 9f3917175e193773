import { describe, it, expect } from 'vitest';
import { existsSync, mkdtempSync, readFileSync, statSync, writeFileSync, promises as fsp } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { spawn } from 'node:child_process';
import { WebSocket } from 'ws';
import { openPtyPair } from '../helpers/pty.js';
import { runCli, EXIT_OK, EXIT_RUNTIME, EXIT_USAGE } from '../../server/src/cli/main.js';
import { seriesFromDump } from '../../server/src/cli/sample-series.js';
import { readTrial } from '../../server/src/dataset/trial-reader.js';
import { bufferIo } from './helpers.js';

const dir = mkdtempSync(join(tmpdir(), 'imu-cli-rec-'));

/** Resolves once `cond()` holds (checked every 20 ms); rejects after 20 s naming `what`. */
async function until(cond: () => boolean, what: string): Promise<void> {
  for (const end = Date.now() + 20_000; !cond(); ) {
    if (Date.now() > end) throw new Error(`timed out waiting for ${what}`);
    await new Promise((r) => setTimeout(r, 20));
  }
}

describe('record', () => {
  it('records every byte from a pty until interrupted', async () => {
    const pair = await openPtyPair();
    const out = join(dir, 'rec.dump');
    const io = bufferIo();
    const done = runCli(['record', '--port', pair.a, '--out', out], io);
    // Conditions, not sleeps: the port open before the first byte, every byte on disk before Ctrl-C.
    await until(() => io.stderr.includes(': open'), 'the port to open');
    const data = Buffer.alloc(200_000);
    for (let i = 0; i < data.length; i++) data[i] = (i * 31 + (i >> 8)) & 0xff;
    // Async writes: a blocking write into a full pty would stall the reader in this same process.
    const fh = await fsp.open(pair.b, 'w');
    for (let i = 0; i < data.length; i += 4096) await fh.write(data, i, Math.min(4096, data.length - i));
    await until(() => existsSync(out) && statSync(out).size >= data.length, 'every byte in the file');
    await fh.close();
    io.interrupt();
    expect(await done).toBe(EXIT_OK);
    expect(readFileSync(out).equals(data)).toBe(true);
    expect(io.stdout).toContain(`${out}: ${data.length} bytes`);
  });

  it('refuses to overwrite an existing file and needs --port and --out', async () => {
    const io = bufferIo();
    expect(await runCli(['record', '--out', join(dir, 'x')], io)).toBe(EXIT_USAGE);
    expect(io.stderr).toContain("required option '--port <path>'");
    const existing = join(dir, 'existing.dump');
    writeFileSync(existing, 'keep');
    const io2 = bufferIo();
    expect(await runCli(['record', '--port', '/dev/null', '--out', existing, '--seconds', '0.01'], io2)).toBe(EXIT_RUNTIME);
    expect(io2.stderr).toMatch(/error IMU_ERR_RECORDING: recording .*existing\.dump: EEXIST: file already exists/);
    expect(readFileSync(existing, 'utf8')).toBe('keep');
  });

  it('a port that never opens: exit 1 with IMU_ERR_PORT_OPEN naming it, no empty file left', async () => {
    const out = join(dir, 'never.dump');
    const io = bufferIo();
    expect(await runCli(['record', '--port', '/dev/imu-test-nonexistent', '--out', out, '--seconds', '0.3'], io)).toBe(EXIT_RUNTIME);
    expect(io.stderr).toMatch(/error IMU_ERR_PORT_OPEN: .*\/dev\/imu-test-nonexistent/);
    expect(io.stdout).not.toContain('bytes');
    expect(existsSync(out)).toBe(false);
  });
});

describe('BROAD trial 02 replay (test/fixtures/make-replay.ts)', () => {
  it('starts about 3 s before the motion of trial 02 and keeps the rest of it', () => {
    const s = seriesFromDump(readFileSync('data/replay/broad-02-synth.dump'));
    const trial = readTrial('data/broad/02_undisturbed_slow_rotation_B.csv.gz');
    const firstMoving = trial.movement.indexOf(1);
    // Every trial sample from 3 s before the motion to the end, one for one.
    const startIdx = trial.length - s.n;
    expect(trial.t[firstMoving] - trial.t[startIdx]).toBeGreaterThan(2.9);
    expect(trial.t[firstMoving] - trial.t[startIdx]).toBeLessThan(3.1);
    const gyroNorm = (i: number): number => Math.hypot(s.gyr[3 * i], s.gyr[3 * i + 1], s.gyr[3 * i + 2]);
    // Still long enough for the start-up bias estimate (~1 s), moving soon after.
    const rate = trial.rateHz;
    for (let i = 0; i < 2.5 * rate; i++) expect(gyroNorm(i)).toBeLessThan(0.05);
    let maxSoon = 0;
    for (let i = Math.round(3 * rate); i < 5 * rate; i++) maxSoon = Math.max(maxSoon, gyroNorm(i));
    expect(maxSoon).toBeGreaterThan(0.2);
  });
});

describe('serve (child process)', () => {
  it('prints the URL, serves hello over ws, stops cleanly on SIGINT with exit 0 and names the closed recording', async () => {
    const child = spawn(process.execPath, ['bin/imu-bridge.js', 'serve', '--replay', 'data/replay/broad-02-synth.dump', '--http-port', '0', '--record-dir', dir], { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '';
    let err = '';
    child.stderr.setEncoding('utf8');
    child.stderr.on('data', (d: string) => (err += d));
    const url = await new Promise<string>((res, rej) => {
      child.stdout.setEncoding('utf8');
      child.stdout.on('data', (d: string) => {
        out += d;
        const m = /open (http:\/\/127\.0\.0\.1:\d+\/)/.exec(out);
        if (m) res(m[1]);
      });
      child.once('exit', (c) => rej(new Error(`exited ${c}: ${out}`)));
    });
    const ws = new WebSocket(url.replace('http', 'ws') + 'ws', { origin: url.slice(0, -1) });
    const first = await new Promise<Record<string, unknown>>((res, rej) => {
      ws.once('message', (d) => res(JSON.parse(String(d))));
      ws.once('error', rej);
    });
    expect(first.type).toBe('hello');
    const reply = new Promise<Record<string, unknown>>((res) =>
      ws.on('message', (d) => {
        const m = JSON.parse(String(d)) as Record<string, unknown>;
        if (m.type === 'reply') res(m);
      }),
    );
    ws.send(JSON.stringify({ type: 'cmd', id: 1, cmd: 'recordStart', args: { name: 'shutdown.dump' } }));
    expect(await reply).toMatchObject({ ok: true });
    ws.close();
    const code = await new Promise<number | null>((res) => {
      child.once('exit', (c) => res(c));
      child.kill('SIGINT');
    });
    expect(code).toBe(0);
    const closed = /recording closed: (\S+shutdown\.dump) \((\d+) bytes\)/.exec(err);
    expect(closed, err).not.toBeNull();
    expect(readFileSync(closed![1]).length).toBe(Number(closed![2]));
  });
});
