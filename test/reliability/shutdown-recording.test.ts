/**
 * SIGTERM / SIGINT / SIGHUP to `serve --port <pty>` while a recording started over the WebSocket runs:
 * the dump is flushed and closed byte-exact, and the process exits 0.
 */
import { describe, it, expect } from 'vitest';
import { readFileSync } from 'node:fs';
import { openPtyPair } from '../helpers/pty.js';
import { PtyDevice, infoFrame, sampleBytes } from './pty-device.js';
import { startServe } from './serve-process.js';
import { connectProbe, sourceIs } from './ws-probe.js';

describe('serve: stopping while recording', () => {
  for (const signal of ['SIGTERM', 'SIGINT', 'SIGHUP'] as const) {
    it(`${signal}: the recording is flushed byte-exact and the process exits 0`, async () => {
      const pair = await openPtyPair();
      const serve = await startServe(['--port', pair.a]);
      const probe = await connectProbe(serve.wsUrl, serve.origin);
      await probe.waitFor(sourceIs('open'), 'source open');
      const reply = await probe.command('recordStart', { name: `stop-${signal}.dump` });
      expect(reply.ok).toBe(true);
      const path = (reply.result as { path: string }).path;
      const dev = await PtyDevice.open(pair.b);
      // Device bytes with some line noise in them: the dump keeps whatever came in.
      const parts = [infoFrame()];
      for (let s = 0; s < 3000; s++) parts.push(s % 500 === 7 ? Buffer.from('noise\x01\x02') : sampleBytes(s));
      await dev.write(Buffer.concat(parts), 2048);
      const total = dev.bytes().length;
      await probe.waitFor((m) => m.type === 'status' && (m.recording as { bytes: number }).bytes === total, `recording of ${total} bytes`);
      serve.child.kill(signal);
      expect(await serve.exited).toBe(0);
      await dev.close();
      expect(readFileSync(path).equals(dev.bytes())).toBe(true);
      expect(serve.output()).toContain('stopping');
    }, 20_000);
  }
});
