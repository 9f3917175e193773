/**
 * Direction coverage of the magnetometer samples collected for calibration: the sphere of
 * directions (seen from the centre of the samples' bounding box, a hard-iron guess) is cut into
 * LON_BINS × LAT_BINS equal-area cells; coverage is the fraction of cells with a sample. Shown as
 * a map, so the user sees which way still needs turning. The server's own coverage (54 bins, after
 * the fit) comes with the `magCalStop` reply.
 */

const LON_BINS = 8;
/** Bands of equal area: equal steps in z = sin(latitude). */
const LAT_BINS = 4;
/** Kept samples (older ones dropped); enough for a full turn at the 100 points/s of `plot`. */
const MAX_POINTS = 6000;

export class MagCoverage {
  /** @param {HTMLCanvasElement} canvas */
  constructor(canvas) {
    this.canvas = canvas;
    /** @type {number[][]} */
    this.points = [];
    this.counts = new Uint32Array(LON_BINS * LAT_BINS);
    this.draw();
  }

  reset() {
    this.points.length = 0;
    this.counts.fill(0);
    this.draw();
  }

  /** @param {(number | null)[][]} mag `[[x…], [y…], [z…]]`, µT */
  add(mag) {
    const [xs, ys, zs] = mag;
    if (!xs || !ys || !zs) return;
    for (let i = 0; i < xs.length; i++) {
      // null: no magnetometer sample yet (JSON has no NaN).
      const x = xs[i];
      const y = ys[i];
      const z = zs[i];
      if (x !== null && y !== null && z !== null && Number.isFinite(x + y + z)) this.points.push([x, y, z]);
    }
    if (this.points.length > MAX_POINTS) this.points.splice(0, this.points.length - MAX_POINTS);
    this.bin();
    this.draw();
  }

  bin() {
    const lo = [Infinity, Infinity, Infinity];
    const hi = [-Infinity, -Infinity, -Infinity];
    for (const p of this.points) {
      for (let a = 0; a < 3; a++) {
        lo[a] = Math.min(lo[a], p[a]);
        hi[a] = Math.max(hi[a], p[a]);
      }
    }
    const c = [0, 1, 2].map((a) => (lo[a] + hi[a]) / 2);
    this.counts.fill(0);
    for (const p of this.points) {
      const x = p[0] - c[0];
      const y = p[1] - c[1];
      const z = p[2] - c[2];
      const n = Math.hypot(x, y, z);
      if (!(n > 1e-9)) continue;
      const lon = Math.min(LON_BINS - 1, Math.floor(((Math.atan2(y, x) + Math.PI) / (2 * Math.PI)) * LON_BINS));
      const lat = Math.min(LAT_BINS - 1, Math.floor(((z / n + 1) / 2) * LAT_BINS));
      this.counts[lat * LON_BINS + lon]++;
    }
  }

  /** Covered fraction 0..1. */
  fraction() {
    let filled = 0;
    for (const k of this.counts) if (k > 0) filled++;
    return filled / this.counts.length;
  }

  draw() {
    const ctx = this.canvas.getContext('2d');
    if (!ctx) return;
    const w = this.canvas.width;
    const h = this.canvas.height;
    const cw = w / LON_BINS;
    const ch = h / LAT_BINS;
    ctx.clearRect(0, 0, w, h);
    for (let lat = 0; lat < LAT_BINS; lat++) {
      for (let lon = 0; lon < LON_BINS; lon++) {
        const k = this.counts[lat * LON_BINS + lon];
        const a = k === 0 ? 0 : Math.min(1, 0.35 + k / 60);
        ctx.fillStyle = k === 0 ? '#1c222b' : `rgba(62, 207, 142, ${a})`;
        // Top row = up (z > 0).
        ctx.fillRect(lon * cw + 1, (LAT_BINS - 1 - lat) * ch + 1, cw - 2, ch - 2);
      }
    }
  }
}
