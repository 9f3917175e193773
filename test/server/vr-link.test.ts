import { describe, it, expect, afterEach } from 'vitest';
import { resolve } from 'node:path';
import { vrLinkBody, vrViewUrls, VR_VIEW_PATH } from '../../server/src/server/vr-link.js';
import { startHttpServer, type HttpServerHandle } from '../../server/src/server/http-server.js';

const IFACES = [
  { address: '127.0.0.1', family: 'IPv4', internal: true },
  { address: '192.168.1.23', family: 'IPv4', internal: false },
  { address: 'fe80::1', family: 'IPv6', internal: false },
  { address: '10.0.0.7', family: 4, internal: false },
];

describe('VR view URLs for a phone', () => {
  it('loopback bind: none (a phone cannot reach it)', () => {
    expect(vrViewUrls('127.0.0.1', 8080)).toEqual([]);
    expect(vrViewUrls('localhost', 8080)).toEqual([]);
  });

  it('wildcard bind: every external IPv4 address', () => {
    expect(vrViewUrls('0.0.0.0', 8080, { interfaces: IFACES })).toEqual([`http://192.168.1.23:8080${VR_VIEW_PATH}`, `http://10.0.0.7:8080${VR_VIEW_PATH}`]);
  });

  it('a given host as it is (IPv6 in brackets); the access token joins the query', () => {
    expect(vrViewUrls('192.168.1.23', 9000)).toEqual(['http://192.168.1.23:9000/vr.html?mode=lens']);
    expect(vrViewUrls('fd00::5', 9000)).toEqual(['http://[fd00::5]:9000/vr.html?mode=lens']);
    expect(vrViewUrls('192.168.1.23', 9000, { token: 'a b' })).toEqual(['http://192.168.1.23:9000/vr.html?mode=lens&token=a%20b']);
  });

  it('link body: a QR code of the first URL, or nothing', () => {
    expect(vrLinkBody([])).toEqual({ urls: [], url: null, svg: null });
    const b = vrLinkBody(['http://10.0.0.7:8080/vr.html?mode=lens']);
    expect(b.url).toBe('http://10.0.0.7:8080/vr.html?mode=lens');
    expect(b.svg).toMatch(/^<svg /);
  });
});

describe('JSON routes of the HTTP server', () => {
  let h: HttpServerHandle | null = null;
  afterEach(async () => {
    await h?.close();
    h = null;
  });

  it('answers an exact path with JSON computed from the handle; other paths stay files', async () => {
    h = await startHttpServer({ port: 0, webDir: resolve('web'), jsonRoutes: { '/api/vr-link': (s) => vrLinkBody(vrViewUrls(s.host, s.port)) } });
    const res = await fetch(`${h.origin}/api/vr-link?x=1`);
    expect(res.status).toBe(200);
    expect(res.headers.get('content-type')).toBe('application/json; charset=utf-8');
    expect(res.headers.get('content-security-policy')).toContain("default-src 'self'");
    expect(await res.json()).toEqual({ urls: [], url: null, svg: null });
    expect((await fetch(`${h.origin}/api/other`)).status).toBe(404);
    expect((await fetch(`${h.origin}/api/vr-link`, { method: 'POST' })).status).toBe(405);
  });
});
