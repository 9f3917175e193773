/**
 * QR codes of a URL (for opening the VR view on a phone): the module matrix from the `qrcode`
 * package, drawn for a terminal (two modules per character cell) and as an SVG for the page.
 */
import QRCode from 'qrcode';

/** Light modules around the symbol, as the standard asks (ISO/IEC 18004: 4). */
const QUIET = 4;

/** A QR symbol: `dark(x, y)` for 0 ≤ x, y < size. */
export interface QrSymbol {
  size: number;
  dark(x: number, y: number): boolean;
}

/** Encodes `text` (byte mode, error correction M: readable with 15 % of the symbol damaged). */
export function qrSymbol(text: string): QrSymbol {
  const m = QRCode.create(text, { errorCorrectionLevel: 'M' }).modules;
  return { size: m.size, dark: (x, y) => m.get(y, x) === 1 };
}

/**
 * The symbol as text lines, two rows per line with half blocks, quiet zone included. With
 * `ansi`, dark on light by escape codes (readable on dark and light terminals alike); without,
 * dark modules are printed as ink (for a light background or a file).
 */
export function qrTerminal(s: QrSymbol, ansi: boolean): string {
  const n = s.size + 2 * QUIET;
  const dark = (x: number, y: number): boolean => x >= QUIET && y >= QUIET && x < n - QUIET && y < n - QUIET && s.dark(x - QUIET, y - QUIET);
  const lines: string[] = [];
  for (let y = 0; y < n; y += 2) {
    let line = '';
    for (let x = 0; x < n; x++) {
      const top = dark(x, y);
      const bottom = y + 1 < n && dark(x, y + 1);
      line += top ? (bottom ? '█' : '▀') : bottom ? '▄' : ' ';
    }
    lines.push(ansi ? `\x1b[30;47m${line}\x1b[0m` : line);
  }
  return lines.join('\n');
}

/** The symbol as a standalone SVG, one unit per module, quiet zone included. */
export function qrSvg(s: QrSymbol): string {
  const n = s.size + 2 * QUIET;
  let path = '';
  for (let y = 0; y < s.size; y++) {
    for (let x = 0; x < s.size; x++) if (s.dark(x, y)) path += `M${x + QUIET} ${y + QUIET}h1v1h-1z`;
  }
  return `<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 ${n} ${n}" shape-rendering="crispEdges"><rect width="${n}" height="${n}" fill="#fff"/><path d="${path}" fill="#000"/></svg>`;
}
