/**
 * The control panels: each sends `{type:'cmd', id, cmd, args}` through the socket and shows the
 * `reply` (errors go to the button's note and to the log). Panels follow `status` messages, so
 * the page always shows what the server is actually doing. Successful changes are not logged
 * here: the server announces each one with its own `log` message.
 */
import { MagCalPanel } from './mag-cal-panel.js';
import { formatBytes } from './status-bar.js';
import { withPrefix } from './log-panel.js';

/** @typedef {import('./ws-client.js').BridgeSocket} BridgeSocket */
/** @typedef {import('./log-panel.js').LogPanel} LogPanel */
/** @typedef {import('./wire.js').ParamSpec} ParamSpec */
/** @typedef {import('./wire.js').FilterDescription} FilterDescription */
/** @typedef {import('./wire.js').CommandName} CommandName */

const $ = (/** @type {string} */ id) => /** @type {any} */ (document.getElementById(id));
const R2D = 180 / Math.PI;

/**
 * Formats a reply's error for a note.
 * @param {{ error: import('./wire.js').ErrorInfo }} reply
 */
function errorText(reply) {
  return withPrefix(reply.error.code, reply.error.message);
}

export class Controls {
  /**
   * @param {BridgeSocket} socket
   * @param {LogPanel} log
   */
  constructor(socket, log) {
    this.socket = socket;
    this.log = log;
    /** @type {FilterDescription[]} */
    this.filters = [];
    this.activeFilter = '';
    /** @type {string[]} */
    this.compare = [];
    this.bind();
    this.magCal = new MagCalPanel((button, cmd, args) => this.run(button, cmd, args));
  }

  /**
   * Runs a command from a button: busy while waiting, error to the log; resolves with the reply.
   * @template {CommandName} K
   * @param {HTMLButtonElement | null} button
   * @param {K} cmd
   * @param {import('./wire.js').CommandArgs<K>} [args]
   */
  async run(button, cmd, args) {
    if (button) {
      button.disabled = true;
      button.classList.add('busy');
    }
    const reply = await this.socket.send(cmd, args);
    if (button) {
      button.disabled = false;
      button.classList.remove('busy');
    }
    if (!reply.ok) this.log.add('error', withPrefix(cmd, reply.error.message), reply.error.code);
    return reply;
  }

  bind() {
    $('filter-select').addEventListener('change', async (/** @type {Event} */ e) => {
      const name = /** @type {HTMLSelectElement} */ (e.target).value;
      const reply = await this.run(null, 'setFilter', { name });
      if (reply.ok) {
        this.activeFilter = name;
        this.renderParams();
      } else $('filter-select').value = this.activeFilter;
    });
    $('btn-reset-filter').addEventListener('click', () => this.run($('btn-reset-filter'), 'resetFilter'));

    const sendPredict = async () => {
      const enabled = $('predict-on').checked;
      const horizonMs = Number($('predict-horizon').value);
      $('predict-horizon-v').textContent = `${horizonMs} ms`;
      await this.run(null, 'setPredict', { enabled, horizonMs });
    };
    $('predict-on').addEventListener('change', sendPredict);
    $('predict-horizon').addEventListener('input', () => ($('predict-horizon-v').textContent = `${$('predict-horizon').value} ms`));
    $('predict-horizon').addEventListener('change', sendPredict);

    $('btn-bias').addEventListener('click', async () => {
      const note = $('bias-result');
      note.className = 'note';
      note.textContent = 'Hold still… estimating for 2 s';
      const reply = await this.run($('btn-bias'), 'estimateBias', { seconds: 2 });
      if (reply.ok) {
        note.className = 'note ok';
        note.textContent = `bias ${reply.result.bias.map((v) => (v * R2D).toFixed(3)).join(' / ')} °/s`;
      } else {
        note.className = 'note err';
        note.textContent = errorText(reply);
      }
    });

    $('btn-record').addEventListener('click', async () => {
      const btn = $('btn-record');
      const starting = !btn.classList.contains('active');
      const reply = starting ? await this.run(btn, 'recordStart') : await this.run(btn, 'recordStop');
      if (!reply.ok) {
        this.showRecording(null, undefined, errorText(reply));
        return;
      }
      btn.classList.toggle('active', starting);
      btn.textContent = starting ? '■ Stop' : '● Record';
      const r = reply.result;
      this.showRecording(r.path, 'bytes' in r ? /** @type {number} */ (r.bytes) : undefined);
    });

    $('btn-replay-pause').addEventListener('click', async () => {
      const btn = $('btn-replay-pause');
      const pausing = btn.dataset.paused !== 'true';
      const reply = await this.run(btn, pausing ? 'replayPause' : 'replayResume');
      if (reply.ok) this.setPaused(pausing);
    });
    $('replay-speed').addEventListener('change', async () => {
      await this.run(null, 'replaySpeed', { speed: Number($('replay-speed').value) });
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

  /** @param {import('./wire.js').HelloMessage} hello */
  setHello(hello) {
    this.filters = hello.filters;
    this.activeFilter = hello.filter;
    this.compare = [...hello.compare];
    const sel = $('filter-select');
    sel.replaceChildren(
      ...this.filters.map((f) => {
        const o = document.createElement('option');
        o.value = f.name;
        o.textContent = `${f.label}${f.usesMag ? '' : ' (6D)'}`;
        o.title = f.description;
        return o;
      }),
    );
    sel.value = this.activeFilter;
    this.renderParams();
    this.renderCompareChecks();
  }

  /** @param {import('./wire.js').ParamValues} [current] current values from status.filter.params */
  renderParams(current) {
    const f = this.filters.find((x) => x.name === this.activeFilter);
    const specs = Object.entries(f?.params ?? {});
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
    for (const [name, p] of specs) {
      const label = document.createElement('label');
      label.textContent = p.type === 'number' && p.unit ? `${p.label} (${p.unit})` : p.label;
      label.title = `${name}: ${p.doc}`;
      const input = document.createElement('input');
      input.name = name;
      input.id = `param-${name}`;
      label.htmlFor = input.id;
      const v = current && Object.hasOwn(current, name) && typeof current[name] === p.type ? current[name] : p.value;
      if (p.type === 'boolean') {
        input.type = 'checkbox';
        input.checked = v === true;
      } else {
        input.type = 'number';
        input.value = String(v);
        input.min = String(p.min);
        input.max = String(p.max);
        input.step = 'any';
      }
      input.addEventListener('change', async () => {
        const value = input.type === 'checkbox' ? input.checked : Number(input.value);
        const reply = await this.run(null, 'setParams', { params: { [name]: value } });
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
        const reply = await this.run(null, 'setCompare', { filters: next });
        if (reply.ok) this.compare = next;
        else box.checked = !box.checked;
        this.limitCompare();
      });
      label.append(box, f.label);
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

  /** @param {import('./wire.js').StatusMessage} st */
  setStatus(st) {
    if (st.filter.name !== this.activeFilter) {
      this.activeFilter = st.filter.name;
      $('filter-select').value = this.activeFilter;
      this.renderParams(st.filter.params);
    }
    const pr = st.predict;
    if (document.activeElement !== $('predict-horizon')) {
      $('predict-on').checked = pr.enabled;
      $('predict-horizon').value = String(pr.horizonMs);
      $('predict-horizon-v').textContent = `${pr.horizonMs} ms`;
    }
    const rec = st.recording;
    const btn = $('btn-record');
    btn.classList.toggle('active', rec.active);
    btn.textContent = rec.active ? '■ Stop' : '● Record';
    if (rec.active) this.showRecording(rec.path, rec.bytes);
    const rp = st.replay;
    $('panel-replay').hidden = !rp;
    if (rp) {
      this.setPaused(rp.paused);
      if (document.activeElement !== $('replay-speed')) this.showSpeed(rp.speed);
      const frac = rp.durationS > 0 ? Math.min(1, rp.positionS / rp.durationS) : 0;
      $('replay-bar').style.width = `${(frac * 100).toFixed(1)}%`;
      $('replay-pos').textContent = `${rp.positionS.toFixed(1)} s of ${rp.durationS.toFixed(1)} s${rp.paused ? ' · paused' : ''}`;
    }
    const cal = st.calibration;
    this.magCal.setStatus(cal);
    // The bias in use, unless an estimate is running or its error is on show.
    const note = $('bias-result');
    if (!$('btn-bias').disabled && note.className !== 'note err') {
      if (cal.startupBias === 'collecting') note.textContent = 'measuring the start-up bias: hold still…';
      else note.textContent = `bias ${cal.gyroBias.map((v) => (v * R2D).toFixed(3)).join(' / ')} °/s`;
    }
  }
}
