/**
 * Live strip charts (uPlot) of the last WINDOW_S seconds. Fed by the server's 10 Hz `plot`
 * batches (never per sample), so redraws stay at 10 Hz while the 3D view runs at display rate.
 */
import uPlot from '/vendor/uplot/uPlot.esm.js';

/** Visible history, s. */
export const WINDOW_S = 10;

const AXIS = { stroke: '#8592a3', grid: { stroke: '#1f2630', width: 1 }, ticks: { stroke: '#2a313c', width: 1 }, size: 36, font: '11px system-ui, sans-serif' };
export const XYZ = [
  { label: 'x', stroke: '#ff6b6b' },
  { label: 'y', stroke: '#5ad17a' },
  { label: 'z', stroke: '#5aa9ff' },
];

/** @typedef {{ label: string, stroke: string, width?: number, dash?: number[] }} SeriesDef */

/**
 * y-axis width, CSS px, that fits its widest tick label (e.g. "-0.005") plus tick and gap, so
 * labels never clip at the chart's left edge. uPlot calls it per layout cycle; later cycles keep
 * the first answer so the layout converges.
 * @param {uPlot} u
 * @param {string[] | null} values
 * @param {number} axisIdx
 * @param {number} cycleNum
 */
function fitLabels(u, values, axisIdx, cycleNum) {
  const axis = /** @type {any} */ (u.axes[axisIdx]);
  if (cycleNum > 1 && axis._size) return axis._size;
  let width = 0;
  if (values) {
    u.ctx.font = axis.font[0];
    for (const v of values) width = Math.max(width, u.ctx.measureText(String(v)).width);
  }
  return Math.max(36, Math.ceil(width / devicePixelRatio + axis.ticks.size + axis.gap + 4));
}

export class StripChart {
  /**
   * @param {HTMLElement} host
   * @param {string} title
   * @param {SeriesDef[]} series
   * @param {{ range?: [number, number] }} [options] fixed y range (else auto)
   */
  constructor(host, title, series, options = {}) {
    this.host = host;
    /** @type {number[]} */
    this.t = [];
    /** @type {(number | null)[][]} null is a gap */
    this.cols = series.map(() => []);
    this.dirty = false;
    const fixed = options.range;
    const size = this.size();
    this.plot = new uPlot(
      {
        title,
        width: size.width,
        height: size.height,
        cursor: { show: false },
        legend: { show: true, live: false },
        scales: {
          x: { time: false },
          y: fixed ? { auto: false, range: fixed } : { auto: true },
        },
        axes: [
          { ...AXIS, values: (_u, vals) => vals.map((v) => `${(v - this.latest()).toFixed(0)} s`) },
          { ...AXIS, size: fitLabels },
        ],
        series: [{}, ...series.map((s) => ({ label: s.label, stroke: s.stroke, width: s.width ?? 1.25, dash: s.dash, points: { show: false } }))],
      },
      [[], ...series.map(() => [])],
      host,
    );
    new ResizeObserver(() => {
      const s = this.size();
      this.plot.setSize(s);
    }).observe(host);
  }

  size() {
    const r = this.host.getBoundingClientRect();
    // Title and legend take about 46 px of the host's height.
    return { width: Math.max(120, Math.floor(r.width)), height: Math.max(60, Math.floor(r.height) - 46) };
  }

  /** Newest time on the chart, s (0 when empty). */
  latest() {
    return this.t.length ? this.t[this.t.length - 1] : 0;
  }

  /**
   * Appends points. A time going backwards (replay restarted, device reset) clears the history.
   * @param {ArrayLike<number>} t times, s
   * @param {ArrayLike<number | null>[]} cols one array per series, same length as t (null: a gap)
   */
  append(t, cols) {
    if (t.length === 0) return;
    if (this.t.length && t[0] < this.latest() - 1) this.clear();
    for (let i = 0; i < t.length; i++) {
      this.t.push(t[i]);
      for (let s = 0; s < this.cols.length; s++) this.cols[s].push(cols[s] ? cols[s][i] : NaN);
    }
    const cut = this.latest() - WINDOW_S;
    let drop = 0;
    while (drop < this.t.length && this.t[drop] < cut) drop++;
    if (drop > 0) {
      this.t.splice(0, drop);
      for (const c of this.cols) c.splice(0, drop);
    }
    this.dirty = true;
  }

  clear() {
    this.t.length = 0;
    for (const c of this.cols) c.length = 0;
    this.dirty = true;
  }

  /** Redraws if data changed since the last redraw. */
  redraw() {
    if (!this.dirty) return;
    this.dirty = false;
    this.plot.setData([this.t, ...this.cols]);
  }
}

/** Width of the gap drawn at a wrap, CSS px. */
const WRAP_GAP_PX = 3;

/**
 * Angles jump when they wrap at ±180° (a decimated point may land half-way); a point more than
 * 90° from its neighbour (9000 °/s at 100 points/s: not head motion) ends a gap, so the chart
 * does not draw a vertical line across. uPlot merges the points of one pixel column into a
 * min–max line and clips only gaps wider than that, so the gap is made WRAP_GAP_PX wide.
 * @param {StripChart} chart
 */
export function breakWraps(chart) {
  const gapS = (WRAP_GAP_PX * WINDOW_S) / Math.max(60, chart.host.clientWidth);
  const t = chart.t;
  for (const c of chart.cols) {
    for (let i = 1; i < c.length; i++) {
      const a = c[i - 1];
      const b = c[i];
      if (a === null || b === null || Math.abs(b - a) <= 90) continue;
      for (let k = i; k >= 0 && t[i] - t[k] < gapS; k--) c[k] = null;
    }
  }
}

/** The four sensor charts under the 3D view. */
export class SensorPlots {
  constructor() {
    const $ = (/** @type {string} */ id) => /** @type {HTMLElement} */ (document.getElementById(id));
    this.gyr = new StripChart($('plot-gyr'), 'Gyro  rad/s', XYZ);
    this.acc = new StripChart($('plot-acc'), 'Accel  m/s²', XYZ);
    this.mag = new StripChart($('plot-mag'), 'Mag  µT', XYZ);
    this.euler = new StripChart($('plot-euler'), 'Euler z-y′-x″  °', [
      { label: 'yaw', stroke: '#f5b642' },
      { label: 'pitch', stroke: '#c792ea' },
      { label: 'roll', stroke: '#4fd6c8' },
    ], { range: [-180, 180] });
  }

  /** @param {import('./wire.js').PlotMessage} msg */
  push(msg) {
    this.gyr.append(msg.t, msg.gyr);
    this.acc.append(msg.t, msg.acc);
    this.mag.append(msg.t, msg.mag);
    this.euler.append(msg.t, msg.eulerDeg);
    breakWraps(this.euler);
    for (const c of [this.gyr, this.acc, this.mag, this.euler]) c.redraw();
  }
}
