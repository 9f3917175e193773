import { describe, expect, it, onTestFinished } from 'vitest';
import { macFromName, SlimeVrSender } from '../../server/src/outputs/slimevr-sender.js';
import { SLIME_PROTOCOL_VERSION } from '../../server/src/outputs/slimevr-packets.js';
import { Pipeline, type MessageSink } from '../../server/src/pipeline/pipeline.js';
import type { OrientationOutput, OrientationUpdate } from '../../server/src/pipeline/orientation-output.js';
import { SyntheticSource } from '../../server/src/sources/synthetic-source.js';
import { quatFromAxisAngle, quatMultiply, quatRotate, type Quat } from '../../server/src/math/quat.js';
import { startFakeSlimeVrServer } from '../helpers/fake-slimevr-server.js';
import { FakeClock } from '../helpers/fake-clock.js';

const silentSink: MessageSink = { broadcastDroppable: () => undefined, broadcast: () => undefined, clientCount: 0, droppedMessages: 0 };
const until = async (cond: () => boolean, ms = 5000): Promise<void> => {
  const end = Date.now() + ms;
  while (!cond()) {
    if (Date.now() > end) throw new Error('timed out');
    await new Promise((r) => setTimeout(r, 10));
  }
};
/** SlimeVR's AXES_OFFSET (TrackersUDPServer.kt): a rotation vector (−π/2, 0, 0) from the tracker's z-up world to its y-up world. */
const AXES_OFFSET = quatFromAxisAngle([1, 0, 0], -Math.PI / 2);

describe('macFromName', () => {
  it('is a stable locally administered unicast address', () => {
    const a = macFromName('ABC123');
    expect(a).toEqual(macFromName('ABC123'));
    expect(a).not.toEqual(macFromName('ABC124'));
    expect(a[0]! & 0x03).toBe(0x02);
  });
});

describe('SlimeVrSender against a SlimeVR server', () => {
  it('handshakes, registers one head sensor, streams the filter’s rotations and answers pings', async () => {
    const server = await startFakeSlimeVrServer();
    onTestFinished(() => server.close());
    const source = new SyntheticSource({ rateHz: 250, motion: { restS: 0 } });
    const pipeline = new Pipeline(source, { startupBias: false });
    const sender = new SlimeVrSender({ port: server.port, deviceName: 'TEST-SERIAL', retryMs: 100 });
    const own: Quat[] = [];
    const spy: OrientationOutput = {
      update: (u: Readonly<OrientationUpdate>) => void own.push([...u.qOut] as Quat),
      status: () => ({ kind: 'api', target: 'test spy', state: 'listening', sent: 0, errors: 0, lastError: null, recenters: false }),
      close: async () => undefined,
    };
    pipeline.addOutput(sender);
    pipeline.addOutput(spy);
    pipeline.start(silentSink);
    try {
      await until(() => server.rotations.length >= 150 && server.pongsOk >= 2);
    } finally {
      await pipeline.stop();
    }
    expect(server.handshakes[0]).toMatchObject({ boardType: 4, imuType: 1, protocolVersion: SLIME_PROTOCOL_VERSION, firmware: 'imu-headtrack' });
    expect(server.handshakes[0]!.mac).toBe([...macFromName('TEST-SERIAL')].map((x) => x.toString(16).padStart(2, '0').toUpperCase()).join(':'));
    expect(server.sensors[0]).toEqual({ sensorId: 0, status: 1, imuType: 1, position: 1, dataType: 0 });
    expect(server.outOfOrder).toBe(0);
    expect(server.pongsWrong).toBe(0);
    // At most 100 Hz although the device runs at 250 Hz.
    expect(server.rotations.length).toBeLessThan(own.length * 0.5);
    // Each received rotation is one of the filter's own (float32 precision), in order.
    let j = 0;
    for (const r of server.rotations) {
      expect(r.sensorId).toBe(0);
      expect(r.dataType).toBe(1);
      while (j < own.length && Math.max(...own[j]!.map((v, k) => Math.abs(v - r.q[k]!))) > 1e-6) j++;
      expect(j).toBeLessThan(own.length);
    }
    // In SlimeVR's y-up world (after its AXES_OFFSET) the sensor's up axis points up for a head that only nods and tilts a little.
    for (const r of server.rotations) {
      const up = quatRotate(quatMultiply(AXES_OFFSET, r.q), [0, 0, 1]);
      expect(up[1]).toBeGreaterThan(Math.cos((40 * Math.PI) / 180));
    }
    expect(sender.status()).toMatchObject({ kind: 'slimevr', state: 'streaming', recenters: true });
  });

  it('handshakes again exactly when the server has been quiet for serverTimeoutMs, retrying every retryMs', async () => {
    const server = await startFakeSlimeVrServer();
    onTestFinished(() => server.close());
    const clock = new FakeClock();
    const sender = new SlimeVrSender({ port: server.port, retryMs: 1000, serverTimeoutMs: 5000, clock });
    onTestFinished(() => sender.close());
    const u: OrientationUpdate = { deviceId: 'simulate:test', seq: 0, tUs: 0, hostMs: 0, q: [1, 0, 0, 0], rate: [0, 0, 0], qOut: [1, 0, 0, 0], predictMs: 0 };
    // The first handshake goes out at once; the real server's answers arrive over loopback.
    await until(() => sender.connectionState === 'streaming');
    expect(server.handshakes).toHaveLength(1);
    sender.update(u);
    await until(() => server.rotations.length === 1);
    server.mute(true);
    clock.advance(5000); // heard at t = 0: not yet more than 5000 ms of silence
    expect(sender.connectionState).toBe('streaming');
    clock.advance(250); // the next poll sees 5250 ms of silence
    expect(sender.connectionState).toBe('handshake');
    expect(sender.status().lastError).toMatch(/no answer from the SlimeVR server for 5000 ms/);
    server.mute(false);
    clock.advance(1000); // a handshake is due retryMs after the last datagram sent
    await until(() => sender.connectionState === 'streaming');
    expect(server.handshakes).toHaveLength(2);
    expect(sender.status().lastError).toBeNull();
  });

  it('refuses bad options naming them', () => {
    expect(() => new SlimeVrSender({ position: 'toString' as never })).toThrow(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION', message: expect.stringContaining("'position'") }));
    expect(() => new SlimeVrSender({ rateHz: 0 })).toThrow(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION' }));
  });
});
