/** Start-up conditions of `serve`: a serial path that is not there yet, and a non-loopback listen address. */
import { beforeAll, describe, it, expect } from 'vitest';
import { openPtyPair } from '../helpers/pty.js';
import { runCli, EXIT_OK } from '../../server/src/cli/main.js';
import { bufferIo } from '../cli/helpers.js';
import { PtyDevice } from './pty-device.js';
import { startServe } from './serve-process.js';
import { connectProbe, sourceIs } from './ws-probe.js';

describe('serve: start-up conditions', () => {
  // runCli loads `serve` lazily; load it here so the in-process tests below time the start, not the module transform.
  beforeAll(() => import('../../server/src/cli/serve-command.js'), 60_000);

  it('--port PATH missing at start: waiting with a clear message, opens by itself when the path appears', async () => {
    const pair = await openPtyPair();
    await pair.kill();
    const serve = await startServe(['--port', pair.a]);
    const probe = await connectProbe(serve.wsUrl, serve.origin);
    const waiting = await probe.waitFor(sourceIs('waiting'), 'source waiting');
    const err = (waiting.source as { error?: { code: string; message: string } }).error!;
    expect(err.code).toBe('IMU_ERR_PORT_OPEN');
    expect(err.message).toContain(pair.a);
    expect(err.message).toMatch(/no such file/i);
    expect(serve.output()).toContain('IMU_ERR_PORT_OPEN');
    await pair.restart();
    await probe.waitFor(sourceIs('open'), 'source open after the path appeared');
    const dev = await PtyDevice.open(pair.b);
    await dev.samples(0, 100, true);
    await probe.waitFor((m) => m.type === 'orientation' && m.seq === 99, 'orientation seq 99');
    await dev.close();
    expect(serve.running).toBe(true);
  }, 20_000);

  it('--host 0.0.0.0 warns what the network can reach and prints the URL with its access token', async () => {
    const io = bufferIo();
    const done = runCli(['serve', '--simulate', '--host', '0.0.0.0', '--http-port', '0'], io);
    const t0 = Date.now();
    while (!io.stdout.includes('open http://') && Date.now() - t0 < 10_000) await new Promise((r) => setTimeout(r, 20));
    io.interrupt();
    expect(await done).toBe(EXIT_OK);
    expect(io.stderr).toContain('warning: listening on 0.0.0.0: anyone on your network can load the page');
    expect(io.stderr).toContain('need the access token in the printed URL');
    expect(io.stdout).toMatch(/open http:\/\/[^\s]+\?token=[A-Za-z0-9_-]{22}/);
    expect(io.stdout).toContain('open http://');
  }, 15_000);

  it('--host 127.0.0.1 (the default) prints no warning', async () => {
    const io = bufferIo();
    const done = runCli(['serve', '--simulate', '--http-port', '0'], io);
    const t0 = Date.now();
    while (!io.stdout.includes('open http://') && Date.now() - t0 < 10_000) await new Promise((r) => setTimeout(r, 20));
    io.interrupt();
    expect(await done).toBe(EXIT_OK);
    expect(io.stderr).not.toContain('warning');
  }, 15_000);
});
