/** `serve --opentrack` / `--slimevr`: a replayed recording reaches opentrack's and SlimeVR's UDP inputs. */
import { createSocket } from 'node:dgram';
import type { AddressInfo } from 'node:net';
import { describe, expect, it } from 'vitest';
import { startServe } from '../reliability/serve-process.js';
import { startFakeSlimeVrServer } from '../helpers/fake-slimevr-server.js';

describe('serve --opentrack', () => {
  it('sends six finite doubles per datagram at the chosen rate and names the target', async () => {
    const rx = createSocket('udp4');
    const packets: number[][] = [];
    rx.on('message', (b) => {
      expect(b.length).toBe(48);
      packets.push([0, 1, 2, 3, 4, 5].map((i) => b.readDoubleLE(i * 8)));
    });
    await new Promise<void>((r) => rx.bind(0, '127.0.0.1', () => r()));
    const port = (rx.address() as AddressInfo).port;
    try {
      const serve = await startServe(['--replay', 'data/replay/broad-02-synth.dump', '--opentrack', `127.0.0.1:${port}`, '--opentrack-rate', '50', '--speed', '4']);
      const t0 = Date.now();
      while (packets.length < 100 && Date.now() - t0 < 10_000) await new Promise((r) => setTimeout(r, 20));
      const span = (Date.now() - t0) / 1000;
      expect(serve.output()).toContain(`opentrack → udp 127.0.0.1:${port}`);
      serve.child.kill('SIGTERM');
      expect(await serve.exited).toBe(0);
      expect(packets.length).toBeGreaterThanOrEqual(100);
      // 50 Hz, not the recording's sample rate: at most the rate over the time it took, plus the grid's first packet.
      expect(packets.length).toBeLessThanOrEqual(Math.ceil(50 * span) + 2);
      for (const p of packets) {
        expect(p.slice(0, 3)).toEqual([0, 0, 0]);
        expect(p.slice(3).every((v) => Number.isFinite(v) && Math.abs(v) <= 180)).toBe(true);
      }
      // The demo recording (a slow rotation from 3 s on) at 4× speed: the angles move.
      const span3 = [3, 4, 5].map((k) => Math.max(...packets.map((p) => p[k]!)) - Math.min(...packets.map((p) => p[k]!)));
      expect(Math.max(...span3)).toBeGreaterThan(5);
    } finally {
      rx.close();
    }
  });

  it('refuses a malformed target naming the option', async () => {
    await expect(startServe(['--replay', 'test/fixtures/broad07-fast-rotation-10s.dump', '--opentrack', 'nowhere:99999'])).rejects.toThrow(/opentrack/);
  });
});

describe('serve --slimevr', () => {
  it('registers with a SlimeVR server as a tracker at the chosen body position and streams rotations', async () => {
    const server = await startFakeSlimeVrServer();
    try {
      const serve = await startServe(['--replay', 'data/replay/broad-02-synth.dump', '--slimevr', `127.0.0.1:${server.port}`, '--slimevr-position', 'chest']);
      const t0 = Date.now();
      while (server.rotations.length < 50 && Date.now() - t0 < 10_000) await new Promise((r) => setTimeout(r, 20));
      expect(serve.output()).toContain(`slimevr → udp 127.0.0.1:${server.port}`);
      serve.child.kill('SIGTERM');
      expect(await serve.exited).toBe(0);
      expect(server.handshakes.length).toBeGreaterThanOrEqual(1);
      expect(server.sensors[0]).toMatchObject({ sensorId: 0, status: 1, position: 4 });
      expect(server.rotations.length).toBeGreaterThanOrEqual(50);
      for (const r of server.rotations) expect(Math.hypot(...r.q)).toBeCloseTo(1, 5);
    } finally {
      await server.close();
    }
  });

  it('refuses an unknown body position', async () => {
    await expect(startServe(['--replay', 'data/replay/broad-02-synth.dump', '--slimevr', '--slimevr-position', '__proto__'])).rejects.toThrow(/slimevr-position/);
  });
});
