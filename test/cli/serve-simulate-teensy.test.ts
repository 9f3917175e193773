/** `serve --simulate teensy`: the bridge runs on the virtual Teensy (the firmware built for the host) and stops it on exit. */
import { describe, expect, it } from 'vitest';
import { existsSync } from 'node:fs';
import { EXIT_OK, EXIT_USAGE, runCli } from '../../server/src/cli/main.js';
import { bufferIo } from './helpers.js';
import { connectProbe } from '../reliability/ws-probe.js';

describe('serve --simulate teensy', () => {
  it('streams orientation from the virtual Teensy and stops the board on exit', async () => {
    const io = bufferIo();
    const done = runCli(['serve', '--simulate', 'teensy', '--http-port', '0'], io);
    const t0 = Date.now();
    while (!io.stdout.includes('open http://') && Date.now() - t0 < 40_000) await new Promise((r) => setTimeout(r, 20));
    const url = /open (http:\/\/[^\s]+\/)/.exec(io.stdout)?.[1];
    expect(url, io.stdout + io.stderr).toBeDefined();
    const board = /virtual Teensy \(firmware\/virtual\/\) at (\S+)/.exec(io.stderr)?.[1];
    expect(board, io.stderr).toBeDefined();
    expect(existsSync(board!)).toBe(true);
    const probe = await connectProbe(`${url!.replace(/^http/, 'ws')}ws`, url!.slice(0, -1));
    await probe.waitFor((m) => m.type === 'orientation' && (m.seq as number) > 200, 'orientation from the board');
    probe.close();
    io.interrupt();
    expect(await done).toBe(EXIT_OK);
    expect(existsSync(board!)).toBe(false);
  }, 90_000);

  it('rejects an unknown kind', async () => {
    const io = bufferIo();
    expect(await runCli(['serve', '--simulate', 'arduino', '--http-port', '0'], io)).toBe(EXIT_USAGE);
    expect(io.stderr).toContain("option '--simulate': unknown kind 'arduino' (valid: synthetic, teensy)");
  });
});
