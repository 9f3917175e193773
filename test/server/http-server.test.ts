import { describe, it, expect, beforeAll, afterAll } from 'vitest';
import { mkdtempSync, mkdirSync, symlinkSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { request } from 'node:http';
import { startHttpServer, type HttpServerHandle } from '../../server/src/server/http-server.js';

let h: HttpServerHandle;
const web = mkdtempSync(join(tmpdir(), 'imu-web-'));

function get(path: string, method = 'GET', host?: string): Promise<{ status: number; headers: Record<string, string | string[] | undefined>; body: string }> {
  return new Promise((res, rej) => {
    const req = request({ host: '127.0.0.1', port: h.port, path, method, headers: host ? { host } : {} }, (r) => {
      let body = '';
      r.setEncoding('utf8');
      r.on('data', (d: string) => (body += d));
      r.on('end', () => res({ status: r.statusCode ?? 0, headers: r.headers, body }));
    });
    req.on('error', rej);
    req.end();
  });
}

beforeAll(async () => {
  writeFileSync(join(web, 'index.html'), '<!doctype html><script type="importmap">{"imports":{}}</script><script src="app.js" type="module"></script>');
  mkdirSync(join(web, 'js'));
  writeFileSync(join(web, 'js', 'app.js'), 'export {};');
  writeFileSync(join(web, 'style.css'), 'body{}');
  // Links inside the served folder: one out of it, one within it.
  const outside = mkdtempSync(join(tmpdir(), 'imu-outside-'));
  writeFileSync(join(outside, 'secret.txt'), 'secret');
  symlinkSync(join(outside, 'secret.txt'), join(web, 'leak.txt'));
  symlinkSync(outside, join(web, 'leakdir'));
  symlinkSync(join(web, 'style.css'), join(web, 'alias.css'));
  h = await startHttpServer({ host: '127.0.0.1', port: 0, webDir: web });
});
afterAll(async () => {
  await h.close();
});

describe('http server: edges', () => {
  it('does not follow a symbolic link out of the served folder, but serves one that stays inside', async () => {
    expect((await get('/leak.txt')).status).toBe(404);
    expect((await get('/leakdir/secret.txt')).status).toBe(404);
    const inside = await get('/alias.css');
    expect(inside.status).toBe(200);
    expect(inside.body).toBe('body{}');
  });

  it('compares the Host header case-insensitively (LOCALHOST is the page’s own host)', async () => {
    expect((await get('/', 'GET', `LOCALHOST:${h.port}`)).status).toBe(200);
    expect((await get('/', 'GET', `Evil.example:${h.port}`)).status).toBe(421);
  });
});

describe('http server', () => {
  it('serves the page with CSP, nosniff and the import map hash', async () => {
    const r = await get('/');
    expect(r.status).toBe(200);
    expect(r.headers['content-type']).toBe('text/html; charset=utf-8');
    expect(r.headers['x-content-type-options']).toBe('nosniff');
    const csp = String(r.headers['content-security-policy']);
    expect(csp).toContain(`connect-src 'self' ws://127.0.0.1:${h.port}`);
    expect(csp).toMatch(/script-src 'self' 'sha256-[A-Za-z0-9+/=]+'/);
    expect(h.origin).toBe(`http://127.0.0.1:${h.port}`);
  });

  it('serves JS and CSS with their MIME types, and the vendored libraries', async () => {
    expect((await get('/js/app.js')).headers['content-type']).toBe('text/javascript; charset=utf-8');
    expect((await get('/style.css')).headers['content-type']).toBe('text/css; charset=utf-8');
    const three = await get('/vendor/three/three.module.js', 'HEAD');
    expect(three.status).toBe(200);
    expect(three.headers['content-type']).toBe('text/javascript; charset=utf-8');
    expect((await get('/vendor/three/addons/controls/OrbitControls.js', 'HEAD')).status).toBe(200);
    expect((await get('/vendor/uplot/uPlot.esm.js', 'HEAD')).status).toBe(200);
    expect((await get('/vendor/uplot/uPlot.min.css', 'HEAD')).headers['content-type']).toBe('text/css; charset=utf-8');
  });

  it('refuses traversal, hidden files and unknown paths with 404, other methods with 405', async () => {
    for (const p of ['/../package.json', '/%2e%2e/package.json', '/vendor/three/%2e%2e/package.json', '/vendor/uplot/..%2f..%2fpackage.json', '/a%00', '/nope.js', '/js']) {
      const r = await get(p);
      expect(r.status, p).toBe(404);
      expect(r.headers['content-security-policy'], p).toBeDefined();
    }
    const post = await get('/', 'POST');
    expect(post.status).toBe(405);
    expect(post.headers.allow).toBe('GET, HEAD');
  });

  it('answers only to its own host names (DNS rebinding)', async () => {
    expect((await get('/', 'GET', `localhost:${h.port}`)).status).toBe(200);
    expect((await get('/', 'GET', 'evil.example:80')).status).toBe(421);
  });

  it('reports a taken port as IMU_ERR_BAD_OPTION', async () => {
    await expect(startHttpServer({ port: h.port, webDir: web })).rejects.toMatchObject({ code: 'IMU_ERR_BAD_OPTION' });
  });
});

describe('http server: a course folder (--course-dir)', () => {
  it('serves it at /course/ with the inline styles and the course endpoint its pages need, and no symlink out of it', async () => {
    const course = mkdtempSync(join(tmpdir(), 'imu-course-dir-'));
    const outside = mkdtempSync(join(tmpdir(), 'imu-outside-'));
    writeFileSync(join(course, 'index.html'), '<html><style>body{}</style><div style="color:red">x</div></html>');
    writeFileSync(join(outside, 'secret.txt'), 'secret');
    symlinkSync(join(outside, 'secret.txt'), join(course, 'link.txt'));
    symlinkSync(outside, join(course, 'linkdir'));
    const c = await startHttpServer({
      host: '127.0.0.1',
      port: 0,
      webDir: web,
      extraMounts: [{ prefix: '/course/', dir: course, csp: { inlineStyle: true, connect: ['ws://localhost:8081'] } }],
    });
    const prev = h;
    h = c;
    try {
      const r = await get('/course/');
      expect(r.status).toBe(200);
      expect(r.headers['content-security-policy']).toMatch(/style-src 'self' 'unsafe-inline'/);
      expect(r.headers['content-security-policy']).toMatch(/connect-src 'self' ws:\/\/127\.0\.0\.1:\d+ ws:\/\/localhost:8081/);
      expect((await get('/course/link.txt')).status).toBe(404);
      expect((await get('/course/linkdir/secret.txt')).status).toBe(404);
      expect((await get('/course/../index.html')).status).not.toBe(200);
      // The bridge's own page keeps the strict policy.
      expect((await get('/')).headers['content-security-policy']).toMatch(/style-src 'self';/);
    } finally {
      h = prev;
      await c.close();
    }
  });
});
