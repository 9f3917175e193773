/**
 * The control panels: each sends `{type:'cmd', id, cmd, args}` through the socket and shows the
 * `reply` (errors go to the button's note and to the log). Panels follow `status` messages, so
 * the page always shows what the server is actually doing. Successful changes are not logged
 * here: the server announces each one with its own `log` message.
 */
import { MagCoverage } from './mag-coverage.js';
import { formatBytes } from './status-bar.js';
import { withPrefix } from './log-panel.js';

/** @typedef {import('./ws-client.js').BridgeSocket} BridgeSocket */
/** @typedef {import('./log-panel.js').LogPanel} LogPanel */
/** @typedef {{ name: string, value: number | boolean, min?: number, max?: number, step?: number, unit?: string, doc?: string }} ParamSpec */

const $ = (/** @type {string} */ id) => /** @type {any} */ (document.getElementById(id));
const R2D = 180 / Math.PI;

/**
 * Normalises a filter's `params` from `hello` into a list of editable parameters. Accepts
 * `{name: number|boolean}`, `{name: {value|default, min?, max?, step?, unit?, doc?|label?}}` or an
 * array of `{name, value|default, …}`; other value types are left out (there is no input for them).
 * @param {unknown} params
 * @returns {ParamSpec[]}
 */
export function normaliseParams(params) {
  /** @type {ParamSpec[]} */
  const out = [];
  /** @param {string} name @param {any} p */
  const add = (name, p) => {
    if (typeof p === 'number' || typeof p === 'boolean') out.push({ name, value: p });
    else if (p && typeof p === 'object') {
      const value = p.value !== undefined ? p.value : p.default;
      if (typeof value !== 'number' && typeof value !== 'boolean') return;
      out.push({ name, value, min: p.min, max: p.max, step: p.step, unit: p.unit, doc: p.doc ?? p.label ?? p.description });
    }
  };
  if (Array.isArray(params)) for (const p of params) add(p?.name, p);
  else if (params && typeof params === 'object') for (const [k, v] of Object.entries(params)) add(k, v);
  return out.filter((p) => typeof p.name === 'string');
}

/**
 * Formats a reply's error for a note.
 * @param {import('./ws-client.js').Reply} reply
 */
function errorText(reply) {
  return reply.error ? withPrefix(reply.error.code, reply.error.message) : 'failed';
}

export class Controls {
  /**
   * @param {BridgeSocket} socket
   * @param {LogPanel} log
   */
  constructor(socket, log) {
    this.socket = socket;
    this.log = log;
    /** @type {any[]} */
    this.filters = [];
    this.activeFilter = '';
    /** @type {string[]} */
    this.compare = [];
    this.calibrating = false;
    this.coverage = new MagCoverage($('magcal-coverage'));
    this.bind();
  }

  /**
   * Runs a command from a button: busy while waiting, error to the log; resolves with the reply.
   * @param {HTMLButtonElement | null} button
   * @param {string} cmd
   * @param {object} [args]
   */
  async run(button, cmd, args = {}) {
    if (button) {
      button.disabled = true;
      button.classList.add('busy');
    }
    const reply = await this.socket.send(cmd, args);
    if (button) {
      button.disabled = false;
      button.classList.remove('busy');
    }
    if (!reply.ok) this.log.add('error', withPrefix(cmd, reply.error?.message ?? 'failed'), reply.error?.code);
    return reply;
  }

  bind() {
    $('filter-select').addEventListener('change', async (/** @type {Event} */ e) => {
      const name = /** @type {HTMLSelectElement} */ (e.target).value;
      const reply = await this.run(null, 'set_filter', { name });
      if (reply.ok) {
        this.activeFilter = name;
        this.renderParams();
      } else $('filter-select').value = this.activeFilter;
    });
    $('btn-reset-filter').addEventListener('click', () => this.run($('btn-reset-filter'), 'reset_filter'));

    const sendPredict = async () => {
      const enabled = $('predict-on').checked;
      const horizon_ms = Number($('predict-horizon').value);
      $('predict-horizon-v').textContent = `${horizon_ms} ms`;
      await this.run(null, 'set_predict', { enabled, horizon_ms });
    };
    $('predict-on').addEventListener('change', sendPredict);
    $('predict-horizon').addEventListener('input', () => ($('predict-horizon-v').textContent = `${$('predict-horizon').value} ms`));
    $('predict-horizon').addEventListener('change', sendPredict);

    $('btn-bias').addEventListener('click', async () => {
      const note = $('bias-result');
      note.className = 'note';
      note.textContent = 'Hold still… estimating for 2 s';
      const reply = await this.run($('btn-bias'), 'estimate_bias', { seconds: 2 });
      if (reply.ok) {
        const r = /** @type {any} */ (reply.result);
        const b = Array.isArray(r) ? r : r?.bias;
        note.className = 'note ok';
        note.textContent = Array.isArray(b) ? `bias ${b.map((v) => (v * R2D).toFixed(3)).join(' / ')} °/s` : 'bias re-estimated';
      } else {
        note.className = 'note err';
        note.textContent = errorText(reply);
      }
    });

    $('btn-record').addEventListener('click', async () => {
      const btn = $('btn-record');
      const starting = !btn.classList.contains('active');
      const reply = await this.run(btn, starting ? 'record_start' : 'record_stop');
      const r = /** @type {any} */ (reply.result);
      if (reply.ok) {
        btn.classList.toggle('active', starting);
        btn.textContent = starting ? '■ Stop' : '● Record';
        const path = typeof r === 'string' ? r : r?.path;
        this.showRecording(path, r?.bytes);
      } else this.showRecording(null, undefined, errorText(reply));
    });

    $('btn-replay-pause').addEventListener('click', async () => {
      const btn = $('btn-replay-pause');
      const pausing = btn.dataset.paused !== 'true';
      const reply = await this.run(btn, pausing ? 'replay_pause' : 'replay_resume');
      if (reply.ok) this.setPaused(pausing);
    });
    $('replay-speed').addEventListener('change', async () => {
      await this.run(null, 'replay_speed', { speed: Number($('replay-speed').value) });
    });

    $('btn-magcal').addEventListener('click', async () => {
      const btn = $('btn-magcal');
      const starting = !this.calibrating;
      const reply = await this.run(btn, starting ? 'mag_cal_start' : 'mag_cal_stop');
      if (!reply.ok) {
        $('magcal-fit').className = 'note err';
        $('magcal-fit').textContent = errorText(reply);
        return;
      }
      this.setCalibrating(starting);
      if (starting) {
        this.coverage.reset();
        $('magcal-fit').textContent = '';
      } else this.showFit(reply.result);
    });
  }

  /** @param {boolean} paused */
  setPaused(paused) {
    const btn = $('btn-replay-pause');
    btn.dataset.paused = String(paused);
    btn.textContent = paused ? '▶ Resume' : '❚❚ Pause';
  }

  /**
   * Selects the replay speed, adding an option for a speed given on the command line.
   * @param {number} speed
   */
  showSpeed(speed) {
    const sel = $('replay-speed');
    const value = String(speed);
    if (![...sel.options].some((o) => o.value === value)) {
      const o = document.createElement('option');
      o.value = value;
      o.textContent = `${value}×`;
      const after = [...sel.options].find((x) => Number(x.value) > speed);
      sel.insertBefore(o, after ?? null);
    }
    sel.value = value;
  }

  /** @param {boolean} on */
  setCalibrating(on) {
    this.calibrating = on;
    $('btn-magcal').textContent = on ? 'Stop and fit' : 'Start';
    $('magcal-state').textContent = on ? 'Collecting: turn the sensor through every direction.' : 'Turn the sensor through every direction while collecting.';
  }

  /** @param {any} result reply of mag_cal_stop: {offset, softIron, fieldStrength, residualRms, coverage, points, stored} */
  showFit(result) {
    const el = $('magcal-fit');
    el.className = 'note ok';
    if (!result || typeof result !== 'object') {
      el.textContent = 'calibration stored';
      return;
    }
    const parts = [];
    const num = (/** @type {unknown} */ v) => typeof v === 'number' && Number.isFinite(v);
    if (Array.isArray(result.offset)) parts.push(`offset ${result.offset.map((/** @type {number} */ v) => v.toFixed(1)).join(' / ')} µT`);
    if (num(result.fieldStrength)) parts.push(`field ${result.fieldStrength.toFixed(1)} µT`);
    if (num(result.residualRms)) parts.push(`residual ${result.residualRms.toFixed(2)} µT rms`);
    if (num(result.coverage)) {
      parts.push(`coverage ${Math.round(result.coverage * 100)} %`);
      $('magcal-coverage-v').textContent = `${Math.round(result.coverage * 100)} %`;
    }
    if (num(result.points)) parts.push(`${result.points} points`);
    if (result.stored === false) parts.push('not stored (no device serial)');
    el.textContent = parts.length ? parts.join(' · ') : 'calibration stored';
  }

  /**
   * The recording note: the file name (the folder elided, full path in the tooltip) and size, so
   * the Record button keeps its line.
   * @param {string | null | undefined} path
   * @param {number | undefined} bytes
   * @param {string} [error] shown instead when the command failed
   */
  showRecording(path, bytes, error) {
    const el = $('record-info');
    if (error !== undefined) {
      el.textContent = error;
      el.title = error;
      return;
    }
    const size = typeof bytes === 'number' ? ` · ${formatBytes(bytes)}` : '';
    const slash = path ? path.lastIndexOf('/') : -1;
    el.textContent = path ? `${slash >= 0 ? '…/' : ''}${path.slice(slash + 1)}${size}` : '';
    el.title = path ? `${path}${size}` : '';
  }

  /** @param {any} hello the `hello` message */
  setHello(hello) {
    this.filters = Array.isArray(hello.filters) ? hello.filters : [];
    this.activeFilter = hello.filter ?? '';
    this.compare = Array.isArray(hello.compare) ? [...hello.compare] : [];
    const sel = $('filter-select');
    sel.replaceChildren(
      ...this.filters.map((f) => {
        const o = document.createElement('option');
        o.value = f.name;
        o.textContent = `${f.label ?? f.name}${f.usesMag ? '' : ' (6D)'}`;
        return o;
      }),
    );
    sel.value = this.activeFilter;
    this.renderParams();
    this.renderCompareChecks();
  }

  /** @param {Record<string, unknown>} [current] current values from status.filter.params */
  renderParams(current) {
    const f = this.filters.find((x) => x.name === this.activeFilter);
    const specs = normaliseParams(f?.params);
    const host = $('filter-params');
    host.replaceChildren();
    if (specs.length === 0) return;
    const details = document.createElement('details');
    details.open = specs.length <= 4;
    const summary = document.createElement('summary');
    summary.textContent = `Parameters (${specs.length})`;
    const grid = document.createElement('div');
    grid.className = 'params';
    details.append(summary, grid);
    host.append(details);
    for (const p of specs) {
      const label = document.createElement('label');
      label.textContent = p.unit ? `${p.name} (${p.unit})` : p.name;
      label.title = p.doc ?? p.name;
      const input = document.createElement('input');
      input.name = p.name;
      input.id = `param-${p.name}`;
      label.htmlFor = input.id;
      const v = current && typeof current[p.name] === typeof p.value ? current[p.name] : p.value;
      if (typeof p.value === 'boolean') {
        input.type = 'checkbox';
        input.checked = v === true;
      } else {
        input.type = 'number';
        input.value = String(v);
        if (p.min !== undefined) input.min = String(p.min);
        if (p.max !== undefined) input.max = String(p.max);
        input.step = p.step !== undefined ? String(p.step) : 'any';
      }
      input.addEventListener('change', async () => {
        const value = input.type === 'checkbox' ? input.checked : Number(input.value);
        const reply = await this.run(null, 'set_params', { params: { [p.name]: value } });
        input.classList.toggle('err', !reply.ok);
        input.title = reply.ok ? '' : errorText(reply);
      });
      grid.append(label, input);
    }
  }

  renderCompareChecks() {
    const host = $('compare-checks');
    host.replaceChildren();
    for (const f of this.filters) {
      const label = document.createElement('label');
      const box = document.createElement('input');
      box.type = 'checkbox';
      box.value = f.name;
      box.checked = this.compare.includes(f.name);
      box.addEventListener('change', async () => {
        const next = [...host.querySelectorAll('input:checked')].map((b) => /** @type {HTMLInputElement} */ (b).value);
        const reply = await this.run(null, 'set_compare', { filters: next });
        if (reply.ok) this.compare = next;
        else box.checked = !box.checked;
        this.limitCompare();
      });
      label.append(box, f.label ?? f.name);
      host.append(label);
    }
    this.limitCompare();
  }

  /** At most 6 comparison filters (docs/websocket.md). */
  limitCompare() {
    const boxes = /** @type {HTMLInputElement[]} */ ([...$('compare-checks').querySelectorAll('input')]);
    const full = boxes.filter((b) => b.checked).length >= 6;
    for (const b of boxes) b.disabled = full && !b.checked;
  }

  /** @param {any} st a `status` message */
  setStatus(st) {
    if (st.filter?.name && st.filter.name !== this.activeFilter) {
      this.activeFilter = st.filter.name;
      $('filter-select').value = this.activeFilter;
      this.renderParams(st.filter.params);
    }
    const pr = st.predict;
    if (pr && document.activeElement !== $('predict-horizon')) {
      $('predict-on').checked = !!pr.enabled;
      if (typeof pr.horizon_ms === 'number') {
        $('predict-horizon').value = String(pr.horizon_ms);
        $('predict-horizon-v').textContent = `${pr.horizon_ms} ms`;
      }
    }
    const rec = st.recording;
    if (rec) {
      const btn = $('btn-record');
      btn.classList.toggle('active', !!rec.active);
      btn.textContent = rec.active ? '■ Stop' : '● Record';
      if (rec.active) this.showRecording(rec.path, rec.bytes ?? 0);
    }
    const rp = st.replay;
    $('panel-replay').hidden = !rp;
    if (rp) {
      this.setPaused(!!rp.paused);
      if (document.activeElement !== $('replay-speed') && typeof rp.speed === 'number') this.showSpeed(rp.speed);
      const frac = rp.duration_s > 0 ? Math.min(1, rp.position_s / rp.duration_s) : 0;
      $('replay-bar').style.width = `${(frac * 100).toFixed(1)}%`;
      $('replay-pos').textContent = `${(rp.position_s ?? 0).toFixed(1)} s of ${(rp.duration_s ?? 0).toFixed(1)} s${rp.paused ? ' · paused' : ''}`;
    }
    const cal = st.calibration;
    if (cal && typeof cal === 'object') {
      // magCalPoints is a number while a magnetometer calibration collects, else null.
      const collecting = typeof cal.magCalPoints === 'number';
      if (collecting !== this.calibrating) this.setCalibrating(collecting);
      if (collecting) $('magcal-state').textContent = `Collecting (${cal.magCalPoints} points): turn the sensor through every direction.`;
      // The bias in use, unless an estimate is running or its error is on show.
      const note = $('bias-result');
      if (!$('btn-bias').disabled && note.className !== 'note err') {
        if (cal.startupBias === 'collecting') note.textContent = 'measuring the start-up bias: hold still…';
        else if (Array.isArray(cal.gyroBias)) note.textContent = `bias ${cal.gyroBias.map((/** @type {number} */ v) => (v * R2D).toFixed(3)).join(' / ')} °/s`;
      }
    }
  }

  /** @param {any} msg a `plot` message: while calibrating, its mag points fill the coverage map */
  notePlot(msg) {
    if (!this.calibrating || !Array.isArray(msg.mag)) return;
    this.coverage.add(msg.mag);
    const c = this.coverage.fraction();
    $('magcal-coverage-v').textContent = `${Math.round(c * 100)} %`;
  }
}
