import { describe, it, expect } from 'vitest';
import { createHash } from 'node:crypto';
import { contentSecurityPolicy, importMapHashes, securityHeaders } from '../../server/src/server/security-headers.js';

describe('security headers', () => {
  it('CSP allows only self plus the page ws origin and no inline script', () => {
    const csp = contentSecurityPolicy('http://127.0.0.1:8080');
    expect(csp).toContain("default-src 'self'");
    expect(csp).toContain("connect-src 'self' ws://127.0.0.1:8080");
    expect(csp).toMatch(/script-src 'self'(;|$)/);
    expect(csp).not.toContain('unsafe-inline');
    expect(securityHeaders('http://h:1')['X-Content-Type-Options']).toBe('nosniff');
  });

  it('hashes import maps only, not other inline scripts', () => {
    const map = '{"imports":{"three":"/vendor/three/three.module.js"}}';
    const html = `<script type="importmap">${map}</script><script>alert(1)</script>`;
    const hashes = importMapHashes(html);
    expect(hashes).toEqual([`'sha256-${createHash('sha256').update(map).digest('base64')}'`]);
    expect(contentSecurityPolicy('http://h:1', hashes)).toContain(`script-src 'self' ${hashes[0]}`);
  });
});
