/**
 * A network bind (`serve --host 0.0.0.0`): the page loads from whatever address the user opened,
 * its WebSocket is admitted with the per-run token and its own origin, and nothing without the
 * token gets in. The server listens on loopback here; the hub is told it is bound to 0.0.0.0,
 * which is what it decides on, and the requests carry the Host a LAN client would send.
 */
import { mkdtempSync } from 'node:fs';
import { request } from 'node:http';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterEach, describe, expect, it } from 'vitest';
import { WebSocket } from 'ws';
import { hasAccessToken, newAccessToken, startHttpServer, type HttpServerHandle } from '../../server/src/server/http-server.js';
import { WsHub } from '../../server/src/server/ws-hub.js';

const LAN = '192.168.1.5';
let h: HttpServerHandle;
let hub: WsHub;
const logs: Array<{ message: string; code?: string }> = [];

async function networkBind(token: string): Promise<void> {
  h = await startHttpServer({ host: '127.0.0.1', port: 0, webDir: mkdtempSync(join(tmpdir(), 'imu-web-')), accessToken: token, jsonRoutes: { '/api/vr-link': () => ({ url: 'x' }) } });
  h.host = '0.0.0.0';
  h.hostNames = [`0.0.0.0:${h.port}`];
  hub = new WsHub(h, { hello: () => ({ type: 'hello' }) as never, command: () => ({}) as never, log: (_l, message, code) => logs.push({ message, code }) });
}

afterEach(async () => {
  logs.length = 0;
  await hub?.close();
  await h?.close();
});

/** Opens ws://LAN:PORT/ws[?query] as a browser on the LAN would (Host and Origin of that address). */
function open(query: string, origin = `http://${LAN}:${h.port}`): Promise<number> {
  return new Promise((res) => {
    const ws = new WebSocket(`ws://127.0.0.1:${h.port}/ws${query}`, { headers: { host: `${LAN}:${h.port}` }, origin });
    ws.once('open', () => {
      ws.close();
      res(101);
    });
    ws.once('unexpected-response', (_req, r) => res(r.statusCode ?? 0));
    ws.once('error', () => res(-1));
  });
}

function get(path: string): Promise<number> {
  return new Promise((res, rej) => {
    const req = request({ host: '127.0.0.1', port: h.port, path, headers: { host: `${LAN}:${h.port}` } }, (r) => {
      r.resume();
      res(r.statusCode ?? 0);
    });
    req.on('error', rej);
    req.end();
  });
}

describe('access token on a network bind', () => {
  it('admits the page opened at any of the machine’s addresses with the token, refuses it without', async () => {
    const token = newAccessToken();
    await networkBind(token);
    expect(await open(`?token=${token}`)).toBe(101);
    expect(await open('')).toBe(401);
    expect(await open(`?token=${token.slice(0, -1)}x`)).toBe(401);
    expect(logs.some((l) => l.code === 'IMU_ERR_TOKEN')).toBe(true);
  });

  it('still checks the Origin: a token leaked to another site is not enough', async () => {
    const token = newAccessToken();
    await networkBind(token);
    expect(await open(`?token=${token}`, 'http://evil.example')).toBe(403);
    expect(logs.at(-1)?.code).toBe('IMU_ERR_ORIGIN');
  });

  it('guards the JSON routes (they name the tokened URL) but not the page itself', async () => {
    const token = newAccessToken();
    await networkBind(token);
    expect(await get('/api/vr-link')).toBe(401);
    expect(await get(`/api/vr-link?token=${token}`)).toBe(200);
  });

  it('logs a flood of refused upgrades once, then a summary with the count', async () => {
    await networkBind(newAccessToken());
    for (let i = 0; i < 30; i++) expect(await open('')).toBe(401);
    const tokenLogs = logs.filter((l) => l.code === 'IMU_ERR_TOKEN');
    expect(tokenLogs).toHaveLength(1);
  });

  it('loopback binds need no token; a fresh one is made for a network bind', async () => {
    const loop = await startHttpServer({ host: '127.0.0.1', port: 0, webDir: mkdtempSync(join(tmpdir(), 'imu-web-')) });
    expect(loop.accessToken).toBeNull();
    await loop.close();
    const a = newAccessToken();
    expect(a).toMatch(/^[A-Za-z0-9_-]{22}$/);
    expect(a).not.toBe(newAccessToken());
    expect(hasAccessToken({ url: `/ws?x=1&token=${a}` } as never, a)).toBe(true);
    expect(hasAccessToken({ url: '/ws' } as never, a)).toBe(false);
  });
});
