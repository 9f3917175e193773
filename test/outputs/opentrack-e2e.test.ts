/**
 * The whole path to opentrack: the synthetic device (frames through the real decoder, converter and
 * default filter) → pipeline → OpentrackSender → a UDP receiver decoding opentrack's datagrams.
 */
import { createSocket } from 'node:dgram';
import type { AddressInfo } from 'node:net';
import { describe, expect, it } from 'vitest';
import { Pipeline, type MessageSink } from '../../server/src/pipeline/pipeline.js';
import type { OrientationOutput, OrientationUpdate } from '../../server/src/pipeline/orientation-output.js';
import { OpentrackSender } from '../../server/src/outputs/opentrack-sender.js';
import { opentrackAngles } from '../../server/src/outputs/opentrack-pose.js';
import { SyntheticSource } from '../../server/src/sources/synthetic-source.js';
import type { Vec3 } from '../../server/src/math/vec3.js';

const silentSink: MessageSink = { broadcastDroppable: () => undefined, broadcast: () => undefined, clientCount: 0, droppedMessages: 0 };
const angleDiff = (a: number, b: number): number => Math.abs(((a - b + 540) % 360) - 180);

describe('opentrack output end to end', () => {
  it('a receiver sees the filter’s own orientation in opentrack conventions, sample for sample, and the known motion', async () => {
    const rx = createSocket('udp4');
    const packets: number[][] = [];
    rx.on('message', (b) => packets.push([0, 1, 2, 3, 4, 5].map((i) => b.readDoubleLE(i * 8))));
    await new Promise<void>((r) => rx.bind(0, '127.0.0.1', () => r()));
    // Yaw sweep only (heading 0.3 rad, ±0.8 rad), no rest: the truth's opentrack yaw is known at every t.
    const source = new SyntheticSource({ rateHz: 250, motion: { heading: 0.3, yawAmplitude: 0.8, pitchAmplitude: 0.3, rollAmplitude: 0.15, restS: 0 } });
    const pipeline = new Pipeline(source, { startupBias: false });
    const sender = new OpentrackSender({ port: (rx.address() as AddressInfo).port });
    const own: Vec3[] = [];
    const truthAngles: Vec3[] = [];
    let t0Us: number | null = null;
    const spy: OrientationOutput = {
      update(u: Readonly<OrientationUpdate>) {
        own.push(opentrackAngles(u.qOut));
        t0Us ??= u.tUs;
        truthAngles.push(opentrackAngles(source.motion.truthAt((u.tUs - t0Us) / 1e6).q));
      },
      status: () => ({ kind: 'api', target: 'test spy', state: 'listening', sent: 0, errors: 0, lastError: null, recenters: false }),
      close: async () => undefined,
    };
    pipeline.addOutput(sender);
    pipeline.addOutput(spy);
    pipeline.start(silentSink);
    await new Promise((r) => setTimeout(r, 2500));
    await pipeline.stop();
    await new Promise((r) => setTimeout(r, 50));
    rx.close();

    expect(own.length).toBeGreaterThan(250);
    expect(packets.length).toBe(own.length);
    for (let i = 0; i < own.length; i++) {
      expect(packets[i]!.slice(0, 3)).toEqual([0, 0, 0]);
      for (let k = 0; k < 3; k++) expect(angleDiff(packets[i]![3 + k]!, own[i]![k]!)).toBeLessThan(0.5);
    }
    // The filter follows the known motion in opentrack's conventions (after its first second).
    const late = own.slice(250);
    const yawSpan = Math.max(...late.map((a) => a[0])) - Math.min(...late.map((a) => a[0]));
    expect(yawSpan).toBeGreaterThan(10);
    for (let i = 250; i < own.length; i++) {
      for (let k = 0; k < 3; k++) expect(angleDiff(own[i]![k]!, truthAngles[i]![k]!)).toBeLessThan(5);
    }
  });
});
