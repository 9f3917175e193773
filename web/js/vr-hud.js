/**
 * The VR view's corner figures: motion-to-photon (the rendered pose's age since its sample reached
 * the bridge, and the prediction horizon that hides part of it), frame time and mode. Text is
 * refreshed at most every TEXT_PERIOD_MS (faster changes are unreadable).
 */

const TEXT_PERIOD_MS = 100;

export class VrHud {
  /** @param {HTMLElement} parent element the figures float over */
  constructor(parent) {
    this.el = document.createElement('div');
    this.el.className = 'vr-hud';
    this.el.id = 'vr-hud';
    this.m2p = line(this.el, 'vr-hud-m2p', 'motion→photon: time since the sample reached the bridge, and how far ahead the pose is predicted');
    this.frame = line(this.el, 'vr-hud-frame', 'frame interval and the CPU time of this view’s per-frame work');
    this.mode = line(this.el, 'vr-hud-mode', 'mode and viewer parameters');
    parent.append(this.el);
    this.lastMs = -Infinity;
  }

  /** @param {boolean} visible */
  setVisible(visible) {
    this.el.hidden = !visible;
  }

  /**
   * @param {import('./vr-view.js').VrView} view
   * @param {number} nowMs performance.now()
   */
  update(view, nowMs) {
    if (nowMs - this.lastMs < TEXT_PERIOD_MS || this.el.hidden) return;
    this.lastMs = nowMs;
    const f = view.figures;
    const age = Number.isFinite(f.poseAgeMs) ? `${f.poseAgeMs.toFixed(1)} ms` : '—';
    const net = Number.isFinite(f.poseAgeMs) ? ` → ${(f.poseAgeMs - f.horizonMs).toFixed(1)} ms net` : '';
    this.m2p.textContent = `motion→photon ${age} · predicted ${f.horizonMs.toFixed(0)} ms ahead${net}${view.clock.sameClock ? '' : ' (clock offset estimated)'}`;
    const frame = Number.isFinite(f.frameMs) ? `${f.frameMs.toFixed(1)} ms` : '—';
    const cpu = Number.isFinite(f.cpuMs) ? `${f.cpuMs.toFixed(1)} ms` : '—';
    this.frame.textContent = `frame ${frame} (${f.fps.toFixed(0)} fps) · render cpu ${cpu}`;
    const p = view.params;
    const s = view.settings;
    this.mode.textContent =
      s.mode === 'mono'
        ? `mono · fov ${s.monoFovDeg}°`
        : `${s.mode === 'lens' ? 'lens' : 'stereo'} · IPD ${p.ipdMm} mm${s.mode === 'lens' ? ` · K1 ${p.k1.toFixed(2)} K2 ${p.k2.toFixed(2)}` : ''}`;
  }
}

/**
 * @param {HTMLElement} parent
 * @param {string} id
 * @param {string} title
 */
function line(parent, id, title) {
  const d = document.createElement('div');
  d.id = id;
  d.title = title;
  parent.append(d);
  return d;
}
