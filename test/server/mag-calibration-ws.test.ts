/**
 * Magnetometer calibration through the real server (ws client → hub → pipeline → store): a fit of
 * a board lying still is refused with IMU_ERR_CAL_REFUSED naming the failed criteria and nothing
 * is applied or stored; a tumbled board's fit is accepted as pending, kept (stored under the USB
 * serial), and restore-previous and clear act on the store.
 */
import { describe, it, expect, afterEach } from 'vitest';
import { existsSync, mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { WebSocket } from 'ws';
import { startBridge, type Bridge } from '../../server/src/server/bridge.js';
import { CalibrationStore } from '../../server/src/calibration/calibration-store.js';
import { tumblingDevice, TUMBLE_HARD_IRON } from '../helpers/tumbling-device.js';

import type { CalibrationStatus, MagCalResult, StatusMessage } from '../../server/src/contract/ws-messages.js';

interface Msg {
  type: string;
  id?: number;
  ok?: boolean;
  error?: { code: string; message: string };
  result?: unknown;
}
type Status = StatusMessage & { calibration: CalibrationStatus };
const calOf = (reply: Msg): CalibrationStatus => (reply.result as Status).calibration;
let bridge: Bridge | null = null;
afterEach(async () => {
  await bridge?.close();
  bridge = null;
});

async function connect(b: Bridge): Promise<{ cmd(cmd: string, args?: object): Promise<Msg>; status(pred: (s: Status) => boolean): Promise<Status>; close(): void }> {
  const ws = new WebSocket(`ws://127.0.0.1:${b.http.port}/ws`, { origin: b.http.origin });
  const msgs: Msg[] = [];
  const waiters: Array<[(m: Msg) => boolean, (m: Msg) => void]> = [];
  ws.on('message', (d) => {
    const m = JSON.parse(String(d)) as Msg;
    msgs.push(m);
    if (msgs.length > 200) msgs.shift();
    for (const w of [...waiters]) if (w[0](m)) {
      waiters.splice(waiters.indexOf(w), 1);
      w[1](m);
    }
  });
  await new Promise((res, rej) => {
    ws.once('open', res);
    ws.once('error', rej);
  });
  const until = (pred: (m: Msg) => boolean): Promise<Msg> => new Promise((res) => waiters.push([pred, res]));
  let id = 0;
  return {
    cmd: (cmd, args = {}) => {
      const n = ++id;
      ws.send(JSON.stringify({ type: 'cmd', id: n, cmd, args }));
      return until((m) => m.type === 'reply' && m.id === n);
    },
    status: (pred) => until((m) => m.type === 'status' && pred(m as unknown as Status)) as unknown as Promise<Status>,
    close: () => ws.close(),
  };
}

describe('magnetometer calibration over the WebSocket', () => {
  it('refuses a resting board with IMU_ERR_CAL_REFUSED naming gaps and field, and stores and applies nothing', async () => {
    const dir = mkdtempSync(join(tmpdir(), 'imu-magws-'));
    bridge = await startBridge({ source: tumblingDevice({ serialNumber: 'SYN-REST', still: true }), port: 0, recordDir: dir, calibrationStore: new CalibrationStore({ dir }), startupBias: false });
    const c = await connect(bridge);
    expect(await c.cmd('magCalStart')).toMatchObject({ ok: true, result: { collecting: true } });
    // Two seconds at rest: 200 magnetometer points.
    const st = (await c.status((s) => (s.calibration.magCal?.points ?? 0) >= 200)).calibration.magCal!;
    expect(st.gapsPct).toBeGreaterThan(98);
    expect(st.centre).toBe('previous');
    const reply = await c.cmd('magCalStop');
    expect(reply).toMatchObject({ ok: false, error: { code: 'IMU_ERR_CAL_REFUSED' } });
    expect(reply.error!.message).toMatch(/gaps 9\d\.\d % \(need < 15 %\)/);
    expect(reply.error!.message).toMatch(/field/);
    expect(reply.error!.message).toContain('nothing applied or stored');
    const after = calOf(await c.cmd('getStatus'));
    expect(after).toMatchObject({ pending: null, previous: 0, updated: null, magOffset: [0, 0, 0] });
    expect(after.magCal).not.toBeNull(); // still collecting
    expect(existsSync(join(dir, 'calibration.json'))).toBe(false);
    expect(await c.cmd('calKeep')).toMatchObject({ ok: false, error: { code: 'IMU_ERR_CALIBRATION' } });
    expect(await c.cmd('magCalCancel')).toMatchObject({ ok: true, result: { cancelled: true } });
    c.close();
  }, 60_000);

  it('accepts a tumbled board as pending, keeps it under the serial, restores the state before, clears and restores the clear', async () => {
    const dir = mkdtempSync(join(tmpdir(), 'imu-magws-'));
    const store = new CalibrationStore({ dir });
    bridge = await startBridge({ source: tumblingDevice({ serialNumber: 'SYN-1', speed: 4 }), port: 0, recordDir: dir, calibrationStore: store, startupBias: false });
    const c = await connect(bridge);
    expect((await c.cmd('magCalStart')).ok).toBe(true);
    const live = await c.status((s) => s.calibration.magCal !== null && s.calibration.magCal.failed.length === 0 && s.calibration.magCal.points > 1500);
    expect(live.calibration.magCal!.centre).toBe('fit');
    expect(live.calibration.magCal!.cloud.length).toBe(1200);
    const reply = await c.cmd('magCalStop');
    expect(reply).toMatchObject({ ok: true, result: { pending: true } });
    const stop = reply.result as MagCalResult;
    expect(stop.gapsPct).toBeLessThan(15);
    expect(stop.fieldStrength).toBeCloseTo(Math.hypot(0, 20, -45), 0);
    for (let i = 0; i < 3; i++) expect(stop.offset[i]).toBeCloseTo(TUMBLE_HARD_IRON[i], 0);
    expect(calOf(await c.cmd('getStatus'))).toMatchObject({ pending: 'mag', magCal: null });
    expect(existsSync(join(dir, 'calibration.json'))).toBe(false);
    expect(await c.cmd('calKeep')).toMatchObject({ ok: true, result: { kept: 'mag', stored: true } });
    const reread = new CalibrationStore({ dir });
    reread.load();
    expect(reread.get('SYN-1')!.magOffset[0]).toBeCloseTo(TUMBLE_HARD_IRON[0], 0);
    expect(calOf(await c.cmd('getStatus'))).toMatchObject({ pending: null, previous: 1, serial: 'SYN-1' });
    // Restore previous: uncalibrated, as before.
    expect(await c.cmd('calRestorePrevious')).toMatchObject({ ok: true, result: { restored: null } });
    expect(calOf(await c.cmd('getStatus'))).toMatchObject({ magOffset: [0, 0, 0], updated: null, previous: 0 });
    reread.load();
    expect(reread.get('SYN-1')).toBeNull();
    expect(await c.cmd('calRestorePrevious')).toMatchObject({ ok: false, error: { code: 'IMU_ERR_CALIBRATION' } });
    // Calibrate again, keep, clear, restore the clear.
    expect((await c.cmd('magCalStart')).ok).toBe(true);
    await c.status((s) => s.calibration.magCal !== null && s.calibration.magCal.failed.length === 0 && s.calibration.magCal.points > 1500);
    expect((await c.cmd('magCalStop')).ok).toBe(true);
    expect((await c.cmd('calKeep')).ok).toBe(true);
    reread.load();
    const kept = reread.get('SYN-1');
    expect(await c.cmd('calClear')).toMatchObject({ ok: true, result: { cleared: true } });
    reread.load();
    expect(reread.get('SYN-1')).toBeNull();
    expect(calOf(await c.cmd('getStatus')).magOffset).toEqual([0, 0, 0]);
    expect(await c.cmd('calRestorePrevious')).toMatchObject({ ok: true, result: { restored: kept!.updated } });
    reread.load();
    expect(reread.get('SYN-1')).toEqual(kept);
    c.close();
  }, 90_000);
});
