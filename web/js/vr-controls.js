/**
 * The VR view's controls: keys, a settings panel (mode, prediction, viewer parameters) and the
 * URL query that presets them (e.g. `/vr.html?mode=lens&ipd=62`). Every change goes through
 * VrView.setSettings / setParams, which validate.
 */
import { DEFAULT_VIEWER_PARAMS, VIEWER_PARAM_RANGES, viewerOptics } from './viewer-optics.js';
import { HORIZON_RANGE_MS, VR_MODES } from './vr-view.js';

/** Query names of the viewer parameters (short, as typed into a URL). */
const QUERY_PARAMS = Object.freeze({
  k1: 'k1',
  k2: 'k2',
  focalLengthMm: 'focal',
  lensScreenMm: 'lensScreen',
  eyeReliefMm: 'eyeRelief',
  screenWidthMm: 'screenW',
  screenHeightMm: 'screenH',
  ipdMm: 'ipd',
});

const LABELS = Object.freeze({
  k1: 'K1',
  k2: 'K2',
  focalLengthMm: 'lens focal length',
  lensScreenMm: 'lens–screen',
  eyeReliefMm: 'eye relief',
  screenWidthMm: 'screen width',
  screenHeightMm: 'screen height',
  ipdMm: 'IPD',
});

/** The keys, for the help line and docs/vr-view.md. */
export const VR_KEYS = Object.freeze([
  ['F', 'fullscreen on/off'],
  ['R', 'recenter (the current heading becomes straight ahead)'],
  ['M', 'next mode (mono → stereo → lens)'],
  ['P', 'prediction on/off'],
  [', .', 'prediction horizon −/+ 5 ms'],
  ['[ ]', 'IPD −/+ 0.5 mm'],
  ['2 3', 'K1 +/− 0.01'],
  ['4 5', 'K2 +/− 0.01'],
  ['H', 'hide/show figures and panel'],
]);

/**
 * Settings and parameters given in a URL query; unknown names are ignored, bad values throw.
 * @param {string} search `location.search`
 * @returns {{ settings: Partial<import('./vr-view.js').VrSettings>, params: Partial<import('./viewer-optics.js').ViewerParams> }}
 */
export function vrOptionsFromQuery(search) {
  const q = new URLSearchParams(search);
  /** @type {Partial<import('./vr-view.js').VrSettings>} */
  const settings = {};
  /** @type {Record<string, number>} */
  const params = {};
  const mode = q.get('mode');
  if (mode !== null) settings.mode = /** @type {any} */ (mode);
  const predict = q.get('predict');
  if (predict !== null) settings.predict = !(predict === '0' || predict === 'off' || predict === 'false');
  const horizon = q.get('horizon');
  if (horizon !== null) settings.horizonMs = Number(horizon);
  const fov = q.get('fov');
  if (fov !== null) settings.monoFovDeg = Number(fov);
  for (const [name, key] of Object.entries(QUERY_PARAMS)) {
    const v = q.get(key);
    if (v !== null) params[name] = Number(v);
  }
  return { settings, params };
}

export class VrControls {
  /**
   * @param {import('./vr-view.js').VrView} view
   * @param {{ panelParent: HTMLElement, fullscreenTarget: HTMLElement, isActive: () => boolean, hud?: import('./vr-hud.js').VrHud, onChange?: () => void }} o
   */
  constructor(view, o) {
    this.view = view;
    this.o = o;
    this.panel = document.createElement('div');
    this.panel.className = 'vr-panel';
    this.panel.id = 'vr-panel';
    o.panelParent.append(this.panel);
    this.build();
    this.onKey = (/** @type {KeyboardEvent} */ e) => this.key(e);
    window.addEventListener('keydown', this.onKey);
    this.sync();
  }

  build() {
    this.panel.replaceChildren();
    const p = document.createElement('details');
    p.open = true;
    const summary = document.createElement('summary');
    summary.textContent = 'VR view';
    p.append(summary);
    this.panel.append(p);
    this.details = p;
    const row = (/** @type {string} */ cls = 'vr-row') => {
      const r = document.createElement('div');
      r.className = cls;
      p.append(r);
      return r;
    };
    const modes = row();
    this.modeSelect = document.createElement('select');
    this.modeSelect.id = 'vr-mode';
    this.modeSelect.setAttribute('aria-label', 'VR mode');
    for (const m of VR_MODES) this.modeSelect.append(new Option({ mono: 'Mono', stereo: 'Stereo (side by side)', lens: 'Stereo + lens pre-distortion' }[m] ?? m, m));
    this.modeSelect.addEventListener('change', () => this.apply(() => this.view.setSettings({ mode: /** @type {any} */ (this.modeSelect?.value) })));
    const full = button('vr-fullscreen', 'Fullscreen (F)', () => this.toggleFullscreen());
    const center = button('vr-recenter', 'Recenter (R)', () => this.apply(() => this.view.recenter()));
    modes.append(this.modeSelect, full, center);

    const pred = row();
    const label = document.createElement('label');
    label.className = 'switch';
    this.predictBox = document.createElement('input');
    this.predictBox.type = 'checkbox';
    this.predictBox.id = 'vr-predict';
    this.predictBox.addEventListener('change', () => this.apply(() => this.view.setSettings({ predict: this.predictBox?.checked ?? true })));
    label.append(this.predictBox, text('span', 'Predict'));
    this.horizon = document.createElement('input');
    this.horizon.type = 'range';
    this.horizon.id = 'vr-horizon';
    this.horizon.min = String(HORIZON_RANGE_MS.min);
    this.horizon.max = String(HORIZON_RANGE_MS.max);
    this.horizon.step = String(HORIZON_RANGE_MS.step);
    this.horizon.setAttribute('aria-label', 'Prediction horizon');
    this.horizon.addEventListener('input', () => this.apply(() => this.view.setSettings({ horizonMs: Number(this.horizon?.value) })));
    this.horizonV = text('span', '');
    this.horizonV.className = 'unit';
    pred.append(label, this.horizon, this.horizonV);

    /** @type {Record<string, HTMLInputElement>} */
    this.inputs = {};
    const grid = row('vr-params');
    for (const [name, r] of Object.entries(VIEWER_PARAM_RANGES)) {
      const l = document.createElement('label');
      const input = document.createElement('input');
      input.type = 'number';
      input.id = `vr-${QUERY_PARAMS[/** @type {keyof typeof QUERY_PARAMS} */ (name)]}`;
      input.min = String(r.min);
      input.max = String(r.max);
      input.step = String(r.step);
      input.title = `default ${/** @type {Record<string, number>} */ (/** @type {unknown} */ (DEFAULT_VIEWER_PARAMS))[name]}${r.unit ? ' ' + r.unit : ''}`;
      input.addEventListener('change', () => this.apply(() => this.view.setParams({ [name]: Number(input.value) })));
      l.append(text('span', LABELS[/** @type {keyof typeof LABELS} */ (name)]), input, text('span', r.unit));
      grid.append(l);
      this.inputs[name] = input;
    }
    this.optics = row('vr-optics');
    this.error = row('vr-error');
    const help = row('vr-keys');
    help.textContent = VR_KEYS.map(([k, what]) => `${k}: ${what}`).join(' · ');
    /** Filled with the QR code of this view's URL when the bridge is reachable from the network. */
    this.linkBox = row('vr-link');
    this.linkBox.hidden = true;
  }

  /** @param {boolean} open settings unfolded */
  setOpen(open) {
    if (this.details) this.details.open = open;
  }

  /**
   * Runs a change; a RangeError is shown in the panel instead of thrown.
   * @param {() => void} change
   */
  apply(change) {
    try {
      change();
      if (this.error) this.error.textContent = '';
    } catch (err) {
      if (!(err instanceof RangeError)) throw err;
      if (this.error) this.error.textContent = err.message;
    }
    this.sync();
    this.o.onChange?.();
  }

  /** Panel shows the view's current values. */
  sync() {
    const s = this.view.settings;
    const p = /** @type {Record<string, number>} */ (/** @type {unknown} */ (this.view.params));
    if (this.modeSelect) this.modeSelect.value = s.mode;
    if (this.predictBox) this.predictBox.checked = s.predict;
    if (this.horizon) {
      this.horizon.value = String(s.horizonMs);
      this.horizon.disabled = !s.predict;
    }
    if (this.horizonV) this.horizonV.textContent = `${s.horizonMs} ms`;
    for (const [name, input] of Object.entries(this.inputs ?? {})) {
      if (document.activeElement !== input) input.value = String(p[name]);
    }
    if (this.optics) {
      const o = viewerOptics(this.view.params);
      this.optics.textContent = `magnification ${o.magnification.toFixed(1)}× · virtual image ${(o.eyeToImageMm / 1000).toFixed(2)} m from the eye · field of view per eye ${o.fovHorizontalDeg.toFixed(1)}° × ${o.fovVerticalDeg.toFixed(1)}°`;
    }
    const stereo = s.mode !== 'mono';
    const grid = this.panel.querySelector('.vr-params');
    if (grid instanceof HTMLElement) grid.hidden = !stereo;
    if (this.optics) this.optics.hidden = !stereo;
  }

  /** @param {KeyboardEvent} e */
  key(e) {
    if (!this.o.isActive() || e.ctrlKey || e.metaKey || e.altKey) return;
    const t = e.target;
    if (t instanceof HTMLInputElement || t instanceof HTMLSelectElement || t instanceof HTMLTextAreaElement) return;
    const v = this.view;
    const s = v.settings;
    const p = v.params;
    const round = (/** @type {number} */ x) => Math.round(x * 1000) / 1000;
    /** @type {Record<string, () => void>} */
    const actions = {
      f: () => this.toggleFullscreen(),
      r: () => v.recenter(),
      m: () => v.setSettings({ mode: VR_MODES[(VR_MODES.indexOf(s.mode) + 1) % VR_MODES.length] }),
      p: () => v.setSettings({ predict: !s.predict }),
      ',': () => v.setSettings({ horizonMs: Math.max(HORIZON_RANGE_MS.min, s.horizonMs - HORIZON_RANGE_MS.step) }),
      '.': () => v.setSettings({ horizonMs: Math.min(HORIZON_RANGE_MS.max, s.horizonMs + HORIZON_RANGE_MS.step) }),
      '[': () => v.setParams({ ipdMm: round(p.ipdMm - 0.5) }),
      ']': () => v.setParams({ ipdMm: round(p.ipdMm + 0.5) }),
      2: () => v.setParams({ k1: round(p.k1 + 0.01) }),
      3: () => v.setParams({ k1: round(p.k1 - 0.01) }),
      4: () => v.setParams({ k2: round(p.k2 + 0.01) }),
      5: () => v.setParams({ k2: round(p.k2 - 0.01) }),
      h: () => {
        this.panel.hidden = !this.panel.hidden;
        this.o.hud?.setVisible(!this.panel.hidden);
      },
    };
    const action = actions[e.key.toLowerCase()];
    if (!action) return;
    e.preventDefault();
    this.apply(action);
  }

  /** Fullscreen of the view's element; on a phone also landscape, where the browser allows it. */
  toggleFullscreen() {
    if (document.fullscreenElement) {
      void document.exitFullscreen().catch(() => undefined);
      return;
    }
    const el = this.o.fullscreenTarget;
    el.requestFullscreen?.({ navigationUI: 'hide' })
      .then(() => /** @type {any} */ (screen.orientation)?.lock?.('landscape'))
      .catch(() => undefined);
  }

  dispose() {
    window.removeEventListener('keydown', this.onKey);
    this.panel.remove();
  }
}

/**
 * @param {string} id
 * @param {string} label
 * @param {() => void} onClick
 */
function button(id, label, onClick) {
  const b = document.createElement('button');
  b.type = 'button';
  b.id = id;
  b.textContent = label;
  b.addEventListener('click', onClick);
  return b;
}

/**
 * @param {string} tag
 * @param {string} content
 */
function text(tag, content) {
  const el = document.createElement(tag);
  el.textContent = content;
  return el;
}
