/**
 * Issue 10, class 1: outside strings that are Object.prototype member names ('__proto__',
 * 'constructor', 'toString', 'hasOwnProperty') used as a USB serial number (through the port list
 * and a real pty), as calibration entries in the store file, and as filter and parameter names sent
 * over the WebSocket. Each is data: the port opens, the right calibration applies, every refusal
 * carries its code, and the filters stay selectable with their params unchanged.
 */
import { describe, it, expect, afterEach } from 'vitest';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { openPtyPair } from '../helpers/pty.js';
import { SerialSource } from '../../server/src/sources/serial-source.js';
import { startBridge, type Bridge } from '../../server/src/server/bridge.js';
import { CalibrationStore } from '../../server/src/calibration/calibration-store.js';
import { IDENTITY_CALIBRATION } from '../../server/src/calibration/calibration.js';
import { SyntheticSource } from '../../server/src/sources/synthetic-source.js';
import { PtyDevice } from './pty-device.js';
import { allFinite, connectProbe, sourceIs, type WsProbe } from './ws-probe.js';

const PROTO_NAMES = ['__proto__', 'constructor', 'toString', 'hasOwnProperty'] as const;
const STORED_BIAS = [0.01, -0.02, 0.03];

let bridge: Bridge | null = null;
let dir: string | null = null;
afterEach(async () => {
  await bridge?.close();
  bridge = null;
  if (dir !== null) rmSync(dir, { recursive: true, force: true });
  dir = null;
});

/** The reply's error code, or 'ok'. */
async function code(p: WsProbe, cmd: string, args?: object): Promise<string> {
  const r = await p.command(cmd, args);
  return r.ok === true ? 'ok' : String((r.error as { code: string }).code);
}

describe('Object.prototype names as outside data', () => {
  it.each(PROTO_NAMES)('USB serial number %s: the port opens, the stored calibration of exactly that device applies', async (serial) => {
    dir = mkdtempSync(join(tmpdir(), 'imu-hostile-'));
    // The store holds '__proto__' and 'toString' (written as raw JSON text: an own '__proto__' key).
    const entry = JSON.stringify({ ...IDENTITY_CALIBRATION, gyroBias: STORED_BIAS, updated: '2026-01-02T03:04:05.000Z' });
    writeFileSync(join(dir, 'calibration.json'), `{"version":1,"devices":{"__proto__":${entry},"toString":${entry}}}`);
    const stored = serial === '__proto__' || serial === 'toString';
    const pair = await openPtyPair();
    const source = new SerialSource({
      serialNumber: serial,
      silenceTimeoutMs: 0,
      lister: async () => [{ path: pair.a, vendorId: '16C0', productId: '0483', serialNumber: serial }],
    });
    bridge = await startBridge({ source, port: 0, recordDir: dir, calibrationStore: new CalibrationStore({ dir }), startupBias: false });
    const probe = await connectProbe(`ws://127.0.0.1:${bridge.http.port}/ws`, bridge.http.origin);
    await probe.waitFor(sourceIs('open'), 'source open');
    const dev = await PtyDevice.open(pair.b);
    await dev.samples(0, 400, true);
    await probe.waitFor((m) => m.type === 'orientation' && (m.seq as number) >= 399, 'the last sample');
    const st = (await probe.command('getStatus')).result as { calibration: { serial: string | null; gyroBias: number[] }; counters: Record<string, number> };
    expect(st.calibration.serial).toBe(serial);
    expect(st.calibration.gyroBias).toEqual(stored ? STORED_BIAS : [0, 0, 0]);
    for (const o of probe.orientations()) expect(allFinite(o)).toBe(true);
    // The file still has both entries, each under its own name.
    const raw = JSON.parse(readFileSync(join(dir, 'calibration.json'), 'utf8')) as { devices: object };
    expect(Object.keys(raw.devices).sort()).toEqual(['__proto__', 'toString']);
    await dev.close();
  });

  it('filter and parameter names over the WebSocket: unknown names refused with a code, nothing persists, every filter stays selectable', async () => {
    dir = mkdtempSync(join(tmpdir(), 'imu-hostile-'));
    // Hundreds of commands in a row: a bucket that size (the rate limit is tested elsewhere).
    const hub = { commandsPerS: 1000, commandBurst: 1000 };
    bridge = await startBridge({ source: new SyntheticSource({ rateHz: 200 }), port: 0, recordDir: dir, startupBias: false, hub });
    const probe = await connectProbe(`ws://127.0.0.1:${bridge.http.port}/ws`, bridge.http.origin);
    const hello = probe.messages[0].msg as unknown as { filters: Array<{ name: string; params: object }> };
    for (const name of [...PROTO_NAMES, 'valueOf']) {
      expect(await code(probe, 'setFilter', { name })).toMatch(/^IMU_ERR_(UNKNOWN_FILTER|BAD_MESSAGE)$/);
      expect(await code(probe, 'setCompare', { filters: [name] })).toMatch(/^IMU_ERR_(UNKNOWN_FILTER|BAD_MESSAGE)$/);
      expect(await code(probe, 'setParams', { filter: name, params: { beta: 0.1 } })).toMatch(/^IMU_ERR_(UNKNOWN_FILTER|BAD_MESSAGE)$/);
    }
    for (const f of hello.filters) {
      expect(await code(probe, 'setFilter', { name: f.name })).toBe('ok');
      for (const key of PROTO_NAMES) {
        for (const value of [5, true, 'x']) {
          // Raw text: JSON.parse keeps '__proto__' as an own key, as a hostile page would send it.
          const id = `${f.name}-${key}-${String(value)}`;
          const reply = probe.waitFor((m) => m.type === 'reply' && m.id === id, id);
          probe.ws.send(`{"type":"cmd","id":${JSON.stringify(id)},"cmd":"setParams","args":{"params":{${JSON.stringify(key)}:${JSON.stringify(value)}}}}`);
          const r = (await reply) as unknown as { ok: boolean; error?: { code: string } };
          expect(r.ok, id).toBe(false);
          expect(r.error!.code).toMatch(/^IMU_ERR_(BAD_OPTION|BAD_MESSAGE)$/);
        }
      }
    }
    // Every filter selectable again with unchanged params (a persisted 'constructor' param used to make it unselectable).
    for (const f of hello.filters) {
      const r = await probe.command('setFilter', { name: f.name });
      expect(r.ok, f.name).toBe(true);
      expect(Object.keys((r.result as { params: object }).params).sort()).toEqual(Object.keys(f.params).sort());
    }
    expect(await code(probe, 'setFilter', { name: 'vqf' })).toBe('ok');
    await probe.waitFor((m) => m.type === 'orientation', 'orientation');
    for (const o of probe.orientations()) expect(allFinite(o)).toBe(true);
  });
});
