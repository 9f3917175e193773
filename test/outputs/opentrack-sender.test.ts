import { createSocket, type Socket } from 'node:dgram';
import type { AddressInfo } from 'node:net';
import { afterEach, describe, expect, it } from 'vitest';
import { OpentrackSender, parseHostPort } from '../../server/src/outputs/opentrack-sender.js';
import { opentrackAngles } from '../../server/src/outputs/opentrack-pose.js';
import type { OrientationUpdate } from '../../server/src/pipeline/orientation-output.js';
import { quatFromAxisAngle, type Quat } from '../../server/src/math/quat.js';

/** A UDP receiver decoding opentrack's `tracker-udp` datagram: exactly six little-endian doubles. */
async function receiver(): Promise<{ socket: Socket; port: number; packets: number[][]; sizes: number[] }> {
  const socket = createSocket('udp4');
  const packets: number[][] = [];
  const sizes: number[] = [];
  socket.on('message', (b) => {
    sizes.push(b.length);
    packets.push([0, 1, 2, 3, 4, 5].map((i) => b.readDoubleLE(i * 8)));
  });
  await new Promise<void>((r) => socket.bind(0, '127.0.0.1', () => r()));
  return { socket, port: (socket.address() as AddressInfo).port, packets, sizes };
}

const waitFor = async (cond: () => boolean, ms = 3000): Promise<void> => {
  const end = Date.now() + ms;
  while (!cond()) {
    if (Date.now() > end) throw new Error('timed out');
    await new Promise((r) => setTimeout(r, 5));
  }
};

function update(q: Quat, hostMs: number): OrientationUpdate {
  return { deviceId: 'simulate:test', seq: 0, tUs: 0, hostMs, q, rate: [0, 0, 0], qOut: q, predictMs: 0 };
}

const closers: Array<() => unknown> = [];
afterEach(async () => {
  for (const c of closers.splice(0)) await c();
});

describe('parseHostPort', () => {
  it('takes PORT, HOST:PORT and [IPv6]:PORT', () => {
    expect(parseHostPort('4242', 'opentrack')).toEqual({ host: '127.0.0.1', port: 4242 });
    expect(parseHostPort('192.168.1.5:5000', 'opentrack')).toEqual({ host: '192.168.1.5', port: 5000 });
    expect(parseHostPort('[::1]:4242', 'opentrack')).toEqual({ host: '::1', port: 4242 });
  });

  it('refuses a bad port or host naming the option', () => {
    for (const bad of ['0', '70000', 'abc', 'host.example:4242', '1.2.3.4:']) {
      expect(() => parseHostPort(bad, 'opentrack')).toThrow(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION', message: expect.stringContaining("'opentrack'") }));
    }
  });
});

describe('OpentrackSender', () => {
  it('sends 48-byte datagrams of [0, 0, 0, yaw, pitch, roll] in opentrack conventions', async () => {
    const rx = await receiver();
    closers.push(() => rx.socket.close());
    const tx = new OpentrackSender({ port: rx.port });
    closers.push(() => tx.close());
    const q = quatFromAxisAngle([0, 0, 1], (60 * Math.PI) / 180); // nose 30° east of north: turned right by 30°
    tx.update(update(q, 0));
    await waitFor(() => rx.packets.length === 1);
    expect(rx.sizes).toEqual([48]);
    const [x, y, z, yaw, pitch, roll] = rx.packets[0]!;
    expect([x, y, z]).toEqual([0, 0, 0]);
    expect(yaw).toBeCloseTo(30, 9);
    expect(pitch).toBeCloseTo(0, 9);
    expect(roll).toBeCloseTo(0, 9);
    expect(tx.status()).toMatchObject({ kind: 'opentrack', target: `127.0.0.1:${rx.port}`, sent: 1, errors: 0 });
  });

  it('limits the rate on the host clock without bursts after a pause', async () => {
    const rx = await receiver();
    closers.push(() => rx.socket.close());
    const tx = new OpentrackSender({ port: rx.port, rateHz: 100 });
    closers.push(() => tx.close());
    const q: Quat = [1, 0, 0, 0];
    for (let ms = 0; ms < 100; ms++) tx.update(update(q, ms)); // 1 kHz for 100 ms → 10 packets
    expect(tx.sent).toBe(10);
    for (let ms = 1000; ms < 1010; ms++) tx.update(update(q, ms)); // after a 900 ms gap: one, not a burst
    expect(tx.sent).toBe(11);
    await waitFor(() => rx.packets.length === 11);
  });

  it('recenter makes the current heading yaw 0 and keeps later turns relative', async () => {
    const rx = await receiver();
    closers.push(() => rx.socket.close());
    const tx = new OpentrackSender({ port: rx.port });
    closers.push(() => tx.close());
    const heading = (deg: number): Quat => quatFromAxisAngle([0, 0, 1], (deg * Math.PI) / 180);
    tx.update(update(heading(-50), 0));
    tx.recenter();
    tx.update(update(heading(-50), 1));
    tx.update(update(heading(-70), 2)); // 20° further to the right
    await waitFor(() => rx.packets.length === 3);
    expect(rx.packets[0]![3]).toBeCloseTo(140, 6);
    expect(rx.packets[1]![3]).toBeCloseTo(0, 6);
    expect(rx.packets[2]![3]).toBeCloseTo(20, 6);
  });

  it('never sends a non-finite pose (opentrack would drop it) and survives a receiver that is not there', async () => {
    const rx = await receiver();
    const port = rx.port;
    await new Promise<void>((r) => rx.socket.close(() => r())); // nobody listens now
    const tx = new OpentrackSender({ port });
    closers.push(() => tx.close());
    tx.update(update([Number.NaN, 0, 0, 0], 0));
    expect(tx.sent).toBe(0);
    for (let i = 0; i < 5; i++) tx.update(update([1, 0, 0, 0], i));
    expect(tx.sent).toBe(5);
    await new Promise((r) => setTimeout(r, 50));
    expect(opentrackAngles([1, 0, 0, 0]).every(Number.isFinite)).toBe(true);
  });

  it('refuses bad options naming them', () => {
    expect(() => new OpentrackSender({ port: 0 })).toThrow(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION', message: expect.stringContaining("'port'") }));
    expect(() => new OpentrackSender({ rateHz: -1 })).toThrow(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION', message: expect.stringContaining("'rateHz'") }));
    expect(() => new OpentrackSender({ host: 'example.com' })).toThrow(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION', message: expect.stringContaining("'host'") }));
  });
});
