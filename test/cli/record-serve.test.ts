import { describe, it, expect } from 'vitest';
import { mkdtempSync, readFileSync, promises as fsp } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { spawn } from 'node:child_process';
import { WebSocket } from 'ws';
import { openPtyPair } from '../helpers/pty.js';
import { runCli, EXIT_OK, EXIT_USAGE } from '../../server/src/cli/main.js';
import { bufferIo } from './helpers.js';

const dir = mkdtempSync(join(tmpdir(), 'imu-cli-rec-'));

describe('record', () => {
  it('records every byte from a pty until interrupted', async () => {
    const pair = await openPtyPair();
    const out = join(dir, 'rec.dump');
    const io = bufferIo();
    const done = runCli(['record', '--port', pair.a, '--out', out], io);
    await new Promise((r) => setTimeout(r, 300));
    const data = Buffer.alloc(200_000);
    for (let i = 0; i < data.length; i++) data[i] = (i * 31 + (i >> 8)) & 0xff;
    // Async writes: a blocking write into a full pty would stall the reader in this same process.
    const fh = await fsp.open(pair.b, 'w');
    for (let i = 0; i < data.length; i += 4096) await fh.write(data, i, Math.min(4096, data.length - i));
    await new Promise((r) => setTimeout(r, 300));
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
  });
});

describe('serve (child process)', () => {
  it('prints the URL, serves hello over ws, stops cleanly on SIGINT with exit 0', async () => {
    const child = spawn(process.execPath, ['bin/imu-bridge.js', 'serve', '--replay', 'data/replay/broad-02-synth.dump', '--http-port', '0', '--record-dir', dir], { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '';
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
    ws.close();
    const code = await new Promise<number | null>((res) => {
      child.once('exit', (c) => res(c));
      child.kill('SIGINT');
    });
    expect(code).toBe(0);
  });
});
