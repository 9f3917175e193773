/**
 * Flatland view: the flatland roll angle (complementary) against gyro-only and accelerometer-only
 * angles (`orientation.flat`), as a dial and a 10 s chart. Samples arrive per message but the
 * chart is redrawn at 10 Hz from a decimated buffer; the dial follows the newest sample.
 */
import { StripChart } from './plots.js';

const SERIES = [
  { key: 'comp_deg', label: 'complementary', stroke: '#ffffff', width: 2.5 },
  { key: 'gyr_deg', label: 'gyro only', stroke: '#f5b642', width: 1.5 },
  { key: 'acc_deg', label: 'accel only', stroke: '#4fd6c8', width: 1.5 },
];
/** Chart resolution: at most one point per this much device time, s. */
const MIN_DT_S = 0.01;
const U32 = 2 ** 32;

export class FlatlandView {
  /**
   * @param {HTMLCanvasElement} dial
   * @param {HTMLElement} plotHost
   * @param {HTMLElement} legend
   */
  constructor(dial, plotHost, legend) {
    this.dial = dial;
    this.legend = legend;
    this.chart = new StripChart(plotHost, 'Flatland roll  °', SERIES, { range: [-180, 180] });
    /** @type {{gyr_deg: number, acc_deg: number, comp_deg: number} | null} */
    this.latest = null;
    /** @type {number[]} */
    this.pt = [];
    /** @type {number[][]} */
    this.pc = SERIES.map(() => []);
    this.lastTus = -1;
    this.wraps = 0;
    this.lastT = -Infinity;
    this.legendSpans = SERIES.map((s) => {
      const item = document.createElement('span');
      const sw = document.createElement('span');
      sw.className = 'sw';
      sw.style.background = s.stroke;
      const v = document.createElement('span');
      item.append(sw, `${s.label} `, v);
      legend.append(item);
      return v;
    });
  }

  /** @param {any} msg an `orientation` message */
  update(msg) {
    const f = msg.flat;
    if (!f || typeof f.comp_deg !== 'number') return;
    this.latest = f;
    if (typeof msg.t_us !== 'number') return;
    // Device time is u32 µs; unwrap so the chart's time keeps increasing across the wrap.
    if (this.lastTus >= 0 && msg.t_us < this.lastTus - U32 / 2) this.wraps++;
    this.lastTus = msg.t_us;
    const t = (msg.t_us + this.wraps * U32) / 1e6;
    if (t < this.lastT) this.lastT = -Infinity; // restart: the chart clears itself
    if (t - this.lastT < MIN_DT_S) return;
    this.lastT = t;
    this.pt.push(t);
    SERIES.forEach((s, i) => this.pc[i].push(f[s.key]));
  }

  /** Moves buffered points to the chart and redraws it (10 Hz). */
  flush() {
    if (this.pt.length) {
      this.chart.append(this.pt, this.pc);
      this.pt = [];
      this.pc = SERIES.map(() => []);
    }
    this.chart.redraw();
    const f = this.latest;
    if (f) SERIES.forEach((s, i) => (this.legendSpans[i].textContent = `${f[s.key].toFixed(1)}°`));
  }

  /** Draws the dial with one needle per angle (display rate; cheap 2D canvas). */
  drawDial() {
    const ctx = this.dial.getContext('2d');
    if (!ctx) return;
    const w = this.dial.width;
    const r = w / 2 - 14;
    ctx.clearRect(0, 0, w, w);
    ctx.save();
    ctx.translate(w / 2, w / 2);
    ctx.fillStyle = '#141a22';
    ctx.strokeStyle = '#2a313c';
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.arc(0, 0, r, 0, 2 * Math.PI);
    ctx.fill();
    ctx.stroke();
    ctx.fillStyle = '#8592a3';
    ctx.font = '12px system-ui, sans-serif';
    ctx.textAlign = 'center';
    ctx.textBaseline = 'middle';
    for (let d = -150; d <= 180; d += 30) {
      const a = (d * Math.PI) / 180;
      const sx = Math.sin(a);
      const cy = -Math.cos(a);
      ctx.strokeStyle = d === 0 ? '#d6dde6' : '#3a4656';
      ctx.beginPath();
      ctx.moveTo(sx * (r - 10), cy * (r - 10));
      ctx.lineTo(sx * r, cy * r);
      ctx.stroke();
      if (d % 90 === 0) ctx.fillText(`${d > 0 ? '+' : ''}${d}°`, sx * (r - 24), cy * (r - 24));
    }
    if (this.latest) {
      for (let i = SERIES.length - 1; i >= 0; i--) {
        const s = SERIES[i];
        const a = (this.latest[s.key] * Math.PI) / 180;
        ctx.strokeStyle = s.stroke;
        ctx.lineWidth = s.width + 1;
        ctx.lineCap = 'round';
        ctx.beginPath();
        ctx.moveTo(0, 0);
        ctx.lineTo(Math.sin(a) * (r - 30), -Math.cos(a) * (r - 30));
        ctx.stroke();
      }
      ctx.fillStyle = '#ffffff';
      ctx.font = '600 20px ui-monospace, monospace';
      ctx.fillText(`${this.latest.comp_deg.toFixed(1)}°`, 0, r * 0.45);
    } else {
      ctx.fillText('no flatland data from the server', 0, r * 0.45);
    }
    ctx.beginPath();
    ctx.fillStyle = '#d6dde6';
    ctx.arc(0, 0, 5, 0, 2 * Math.PI);
    ctx.fill();
    ctx.restore();
  }
}
