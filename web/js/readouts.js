/** Yaw/pitch/roll (z-y'-x'', degrees), quaternion, filter name and flags over the 3D view. */
import { eulerZyxDeg } from './frame-mapping.js';

/**
 * @param {number} v
 * @param {number} digits
 */
function signed(v, digits) {
  return (v < 0 ? '−' : '+') + Math.abs(v).toFixed(digits);
}

export class Readouts {
  constructor() {
    const $ = (/** @type {string} */ id) => /** @type {HTMLElement} */ (document.getElementById(id));
    this.yaw = $('ro-yaw');
    this.pitch = $('ro-pitch');
    this.roll = $('ro-roll');
    this.quat = $('ro-quat');
    this.filter = $('ro-filter');
    this.flags = $('ro-flags');
    this.flagKey = '';
  }

  /** @param {import('./wire.js').OrientationMessage} msg */
  update(msg) {
    const q = msg.q;
    const e = eulerZyxDeg(q);
    this.yaw.textContent = `${signed(e.yaw, 1)}°`;
    this.pitch.textContent = `${signed(e.pitch, 1)}°`;
    this.roll.textContent = `${signed(e.roll, 1)}°`;
    this.quat.textContent = q.map((c) => signed(c, 4)).join(' ');
    const pred = msg.predictMs !== undefined && msg.qPred ? ` · predicting ${msg.predictMs} ms` : '';
    this.filter.textContent = `${msg.filter}${pred}`;
    const f = msg.flags;
    const key = `${!!f.rest}${!!f.magDisturbed}`;
    if (key !== this.flagKey) {
      this.flagKey = key;
      this.flags.replaceChildren(flag(f.rest ? 'at rest' : 'moving', f.rest ? 'on' : ''), flag(f.magDisturbed ? 'mag disturbed' : 'mag ok', f.magDisturbed ? 'warn' : ''));
    }
  }
}

/**
 * @param {string} text
 * @param {string} tone
 */
function flag(text, tone) {
  const s = document.createElement('span');
  s.className = `flag${tone ? ' ' + tone : ''}`;
  s.textContent = text;
  return s;
}
