import { describe, expect, it, onTestFinished } from 'vitest';
import { WebSocket } from 'ws';
import { CourseWsServer, type CourseWsDeps } from '../../server/src/outputs/course-ws.js';
import type { OrientationUpdate } from '../../server/src/pipeline/orientation-output.js';
import { quatAngleBetween, quatFromAxisAngle, type Quat } from '../../server/src/math/quat.js';

const PAGE = 'http://127.0.0.1:8080';

async function server(stream: 'binary' | 'text' = 'binary', rateHz = 100): Promise<{ s: CourseWsServer; logs: { message: string; code?: string }[]; deps: CourseWsDeps }> {
  const logs: { message: string; code?: string }[] = [];
  const deps: CourseWsDeps = {
    stream: () => stream,
    flat: () => ({ gyrDeg: 1.5, accDeg: -2, compDeg: 0.25 }),
    log: (_l, message, code) => logs.push({ message, code }),
    // The test drives tick() itself: no real timer.
    setInterval: () => setTimeout(() => undefined, 0),
    clearInterval: () => undefined,
  };
  const s = await CourseWsServer.start({ port: 0, rateHz, courseUrl: `${PAGE}/course/` }, deps);
  s.setPageOrigins([PAGE], `${PAGE}/course/`);
  onTestFinished(() => s.close());
  return { s, logs, deps };
}

/** Connects like a course page; resolves with the socket and its messages, or the refusal status. */
function connect(port: number, headers: Record<string, string>, path = '/'): Promise<{ ws: WebSocket; got: string[] } | { status: number }> {
  return new Promise((res) => {
    const ws = new WebSocket(`ws://127.0.0.1:${port}${path}`, { headers });
    const got: string[] = [];
    ws.on('message', (d) => got.push(d.toString()));
    ws.once('open', () => res({ ws, got }));
    ws.once('unexpected-response', (_req, r) => res({ status: r.statusCode ?? 0 }));
    ws.once('error', () => undefined);
  });
}

const until = async (cond: () => boolean, ms = 3000): Promise<void> => {
  const end = Date.now() + ms;
  while (!cond()) {
    if (Date.now() > end) throw new Error('timed out');
    await new Promise((r) => setTimeout(r, 5));
  }
};

function update(q: Quat, acc: [number, number, number], rate: [number, number, number], dt = 0.001): OrientationUpdate {
  return { deviceId: 'simulate:test', seq: 0, tUs: 0, hostMs: 0, q, rate, acc, dt, qOut: q, predictMs: 0 };
}

describe('CourseWsServer', () => {
  it('refuses Origin: null with a log line that says to use --course-dir, and foreign origins, hosts and paths', async () => {
    const { s, logs } = await server();
    expect(await connect(s.port, { Origin: 'null' })).toEqual({ status: 403 });
    expect(logs.at(-1)).toMatchObject({ code: 'IMU_ERR_ORIGIN' });
    expect(logs.at(-1)!.message).toMatch(/opened from disk \(Origin: null.*open it from http:\/\/127\.0\.0\.1:8080\/course\//);
    expect(await connect(s.port, { Origin: 'http://evil.example' })).toEqual({ status: 403 });
    expect(await connect(s.port, {})).toEqual({ status: 403 });
    expect(await connect(s.port, { Origin: PAGE, Host: 'evil.example:8081' })).toEqual({ status: 421 });
    expect(await connect(s.port, { Origin: PAGE }, '/ws')).toEqual({ status: 404 });
    expect(s.refused).toBe(5);
    expect(s.clientCount).toBe(0);
  });

  it("sends THREED lines from the newest state once per tick, not per sample; a page's messages are counted, never forwarded", async () => {
    const { s } = await server();
    const c = await connect(s.port, { Origin: PAGE });
    if (!('ws' in c)) throw new Error('refused');
    c.ws.send('WebSocket is opened.');
    await until(() => s.fromPages === 1 && s.clientCount === 1);
    // A flat board at rest (ENU identity): the course frame's R_x(−90°); gravity on sensor z.
    for (let i = 0; i < 10; i++) s.update(update([1, 0, 0, 0], [0, 0, 9.81], [0, 0, 0]));
    s.tick();
    s.tick(); // no new sample since: nothing more
    await until(() => c.got.length >= 3);
    await new Promise((r) => setTimeout(r, 50));
    expect(c.got).toEqual(['QG 1.000 0.000 0.000 0.000', 'EA -90.000 0.000 0.000', 'QC 0.707 -0.707 0.000 0.000']);
    c.ws.close();
  });

  it('integrates QG from the body rate (gyro only), other modes give FLAT, GYR, ACC, QC; nReads/sec once a second in mode 0', async () => {
    const { s } = await server('binary', 10);
    const c = await connect(s.port, { Origin: PAGE });
    if (!('ws' in c)) throw new Error('refused');
    await until(() => s.clientCount === 1);
    // 1 s at 90°/s about sensor z, 1 kHz.
    for (let i = 0; i < 1000; i++) s.update(update([1, 0, 0, 0], [0, 0, 9.81], [0, 0, Math.PI / 2]));
    s.tick();
    await until(() => c.got.length >= 3);
    const f = c.got[0].split(' ').map(Number);
    expect(quatAngleBetween([f[1], f[2], f[3], f[4]], quatFromAxisAngle([0, 0, 1], Math.PI / 2))).toBeLessThan(0.002);
    for (const [mode, re] of [
      [1, /^FLAT 1\.500 -2\.000 0\.250$/],
      [3, /^GYR: 0\.000 0\.000 90\.000$/],
      [4, /^ACC: 0\.000 0\.000 9\.810$/],
      [5, /^QC 1\.000 0\.000 0\.000 0\.000$/],
    ] as const) {
      s.mode = mode;
      s.update(update([Math.SQRT1_2, Math.SQRT1_2, 0, 0], [0, 0, 9.81], [0, 0, Math.PI / 2]));
      s.tick();
      await until(() => re.test(c.got.at(-1) ?? ''));
    }
    s.mode = 0;
    const before = c.got.length;
    for (let t = 0; t < 10; t++) {
      s.update(update([1, 0, 0, 0], [0, 0, 9.81], [0, 0, 0]));
      s.tick();
    }
    await until(() => c.got.length === before + 1);
    expect(c.got.at(-1)).toMatch(/^nReads\/sec: \d+$/);
    s.resetGyro();
    c.ws.close();
  });

  it("relays a course board's lines and computes nothing for it", async () => {
    const { s } = await server('text');
    const c = await connect(s.port, { Origin: PAGE });
    if (!('ws' in c)) throw new Error('refused');
    await until(() => s.clientCount === 1);
    s.update({ ...update([1, 0, 0, 0], [0, 0, 0], [0, 0, 0]), dt: 0 });
    s.tick();
    s.relay('QC 0.707 0.000 0.707 0.000');
    await until(() => c.got.length === 1);
    expect(c.got).toEqual(['QC 0.707 0.000 0.707 0.000']);
    expect(s.status()).toMatchObject({ kind: 'courseWs', state: '1 page, mode 2', sent: 1 });
    c.ws.close();
  });

  it('says why it cannot listen (IMU_ERR_BAD_OPTION) and listens on loopback only', async () => {
    const { s, deps } = await server();
    await expect(CourseWsServer.start({ port: s.port }, deps)).rejects.toMatchObject({ code: 'IMU_ERR_BAD_OPTION', message: expect.stringMatching(/course-ws.*EADDRINUSE/) });
    await expect(CourseWsServer.start({ host: '0.0.0.0' }, deps)).rejects.toMatchObject({ code: 'IMU_ERR_BAD_OPTION' });
    await expect(CourseWsServer.start({ rateHz: 0 }, deps)).rejects.toMatchObject({ code: 'IMU_ERR_BAD_OPTION' });
  });
});
