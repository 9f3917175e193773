import { describe, it, expect } from 'vitest';
import { createRequire } from 'node:module';
import { qrSvg, qrSymbol, qrTerminal, type QrSymbol } from '../../server/src/server/qr-code.js';

/** jsQR is CommonJS whose types describe an ES default export: load it as what it is. */
const jsQR = createRequire(import.meta.url)('jsqr') as typeof import('jsqr').default;

/** Decodes a module grid (true = dark) with jsQR, an independent decoder, at `scale` px per module. */
function decode(grid: boolean[][], scale = 4): string | null {
  const n = grid.length;
  const w = n * scale;
  const data = new Uint8ClampedArray(w * w * 4);
  for (let y = 0; y < w; y++) {
    for (let x = 0; x < w; x++) {
      const v = grid[Math.floor(y / scale)][Math.floor(x / scale)] ? 0 : 255;
      data.set([v, v, v, 255], (y * w + x) * 4);
    }
  }
  return jsQR(data, w, w)?.data ?? null;
}

/** The terminal text back to modules: each character cell is two modules (top, bottom). */
function gridFromTerminal(text: string): boolean[][] {
  const lines = text.replaceAll('\x1b[30;47m', '').replaceAll('\x1b[0m', '').split('\n');
  const grid: boolean[][] = [];
  for (const line of lines) {
    const chars = [...line];
    grid.push(chars.map((c) => c === '█' || c === '▀'));
    grid.push(chars.map((c) => c === '█' || c === '▄'));
  }
  // An odd module count leaves the last half row light: pad the width to a square.
  return grid.slice(0, [...lines[0]].length);
}

/** The SVG's unit squares back to modules. */
function gridFromSvg(svg: string): boolean[][] {
  const n = Number(/viewBox="0 0 (\d+) \1"/.exec(svg)?.[1]);
  const grid = Array.from({ length: n }, () => new Array<boolean>(n).fill(false));
  for (const m of svg.matchAll(/M(\d+) (\d+)h1v1h-1z/g)) grid[Number(m[2])][Number(m[1])] = true;
  return grid;
}

const URL_ = 'http://192.168.1.23:8080/vr.html?mode=lens';

describe('QR code of the VR view URL', () => {
  it('the symbol decodes to the URL (jsQR)', () => {
    const s: QrSymbol = qrSymbol(URL_);
    const grid = Array.from({ length: s.size + 8 }, (_, y) => Array.from({ length: s.size + 8 }, (_, x) => x >= 4 && y >= 4 && x < s.size + 4 && y < s.size + 4 && s.dark(x - 4, y - 4)));
    expect(decode(grid)).toBe(URL_);
  });

  it('the terminal drawing decodes to the URL, with and without colour codes', () => {
    for (const ansi of [false, true]) {
      const text = qrTerminal(qrSymbol(URL_), ansi);
      expect(text.includes('\x1b[30;47m')).toBe(ansi);
      expect(decode(gridFromTerminal(text))).toBe(URL_);
    }
  });

  it('the SVG decodes to the URL', () => {
    const svg = qrSvg(qrSymbol(URL_ + '&token=abc'));
    expect(svg.startsWith('<svg xmlns="http://www.w3.org/2000/svg"')).toBe(true);
    expect(decode(gridFromSvg(svg))).toBe(URL_ + '&token=abc');
  });
});
