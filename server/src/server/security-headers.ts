/** HTTP security headers for every response: a strict Content-Security-Policy and no MIME sniffing. */
import { createHash } from 'node:crypto';

const IMPORTMAP_RE = /<script\s+type=["']importmap["']\s*>([\s\S]*?)<\/script>/gi;

/**
 * `'sha256-…'` sources for the inline import maps of an HTML page. Import maps cannot be loaded
 * from a file, so exactly these blocks are allowed by hash; every other inline script stays blocked.
 */
export function importMapHashes(html: string): string[] {
  const out: string[] = [];
  for (const m of html.matchAll(IMPORTMAP_RE)) {
    out.push(`'sha256-${createHash('sha256').update(m[1], 'utf8').digest('base64')}'`);
  }
  return out;
}

/** What a folder's pages need beyond the strict policy (the course's pages, `--course-dir`). */
export interface CspRelax {
  /** More WebSocket/fetch targets, e.g. `ws://localhost:8081`. */
  connect?: readonly string[];
  /** Inline `<style>` blocks and `style` attributes (the course's pages use them). */
  inlineStyle?: boolean;
}

/** The CSP for a page served at `origin` (`http://HOST:PORT`), with extra script hashes. */
export function contentSecurityPolicy(origin: string, scriptHashes: readonly string[] = [], relax: CspRelax = {}): string {
  const wsOrigin = origin.replace(/^http/, 'ws');
  return [
    "default-src 'self'",
    `script-src 'self'${scriptHashes.map((h) => ' ' + h).join('')}`,
    relax.inlineStyle === true ? "style-src 'self' 'unsafe-inline'" : "style-src 'self'",
    "img-src 'self' data:",
    `connect-src 'self' ${wsOrigin}${(relax.connect ?? []).map((c) => ' ' + c).join('')}`,
    "object-src 'none'",
    "base-uri 'none'",
    "frame-ancestors 'none'",
    "form-action 'none'",
  ].join('; ');
}

/** Headers sent with every response (files and errors alike). */
export function securityHeaders(origin: string, scriptHashes: readonly string[] = [], relax: CspRelax = {}): Record<string, string> {
  return {
    'Content-Security-Policy': contentSecurityPolicy(origin, scriptHashes, relax),
    'X-Content-Type-Options': 'nosniff',
    'Referrer-Policy': 'no-referrer',
    'Cross-Origin-Opener-Policy': 'same-origin',
    'Cache-Control': 'no-cache',
  };
}
