/**
 * The course board panel (docs/course.md): shown only while the device speaks the course text
 * stream. It names the firmware and what it can and cannot do, shows the board's mode, read rate,
 * bias/variance and pose lines from `status.course`, and sends `courseKey` for the mode buttons
 * (base-station A/B/C on the pose-tracking firmware), reset (`r`) and bias (`b`).
 */
import { withPrefix } from './log-panel.js';

/** @typedef {import('./ws-client.js').BridgeSocket} BridgeSocket */
/** @typedef {import('./log-panel.js').LogPanel} LogPanel */

const $ = (/** @type {string} */ id) => /** @type {any} */ (document.getElementById(id));

const STREAM_MODES = ['INFO', 'FLAT', 'THREED', 'GYR', 'ACC', 'QC'];
const BASE_STATION_MODES = ['A', 'B', 'C'];
const FIRMWARE_NAMES = /** @type {Record<string, string>} */ ({
  orientation: 'IMU homework firmware',
  'pose-tracking': 'pose-tracking firmware',
  unknown: 'course firmware (which one: not known yet)',
});

/** @param {unknown} v @param {number} digits */
function triple(v, digits) {
  return Array.isArray(v) ? v.map((x) => Number(x).toFixed(digits)).join(' ') : '—';
}

export class CoursePanel {
  /**
   * @param {BridgeSocket} socket
   * @param {LogPanel} log
   */
  constructor(socket, log) {
    this.socket = socket;
    this.log = log;
    /** Which button set is drawn: 'stream' | 'base-station' | '' */
    this.buttons = '';
    $('btn-course-reset').addEventListener('click', () => this.send($('btn-course-reset'), 'r'));
    $('btn-course-bias').addEventListener('click', () => this.send($('btn-course-bias'), 'b'));
  }

  /**
   * @param {HTMLButtonElement} button
   * @param {import('./wire.js').CourseKey} key
   */
  async send(button, key) {
    button.disabled = true;
    const reply = await this.socket.send('courseKey', { key });
    button.disabled = false;
    if (!reply.ok) this.log.add('error', withPrefix('courseKey', reply.error.message), reply.error.code);
  }

  /** @param {string} kind 'stream' | 'base-station' */
  drawButtons(kind) {
    if (kind === this.buttons) return;
    this.buttons = kind;
    const host = $('course-modes');
    host.replaceChildren();
    const names = kind === 'base-station' ? BASE_STATION_MODES : STREAM_MODES;
    names.forEach((name, digit) => {
      const b = document.createElement('button');
      b.type = 'button';
      b.textContent = kind === 'base-station' ? `base ${name}` : `${digit} ${name}`;
      b.dataset.digit = String(digit);
      b.title = kind === 'base-station' ? `send '${digit}': base-station mode ${name}` : `send '${digit}': stream mode ${name}`;
      b.addEventListener('click', () => this.send(b, /** @type {import('./wire.js').CourseKey} */ (String(digit))));
      host.append(b);
    });
  }

  /** @param {import('./wire.js').StatusMessage} st */
  setStatus(st) {
    const c = st.course;
    $('panel-course').hidden = !c;
    if (!c) return;
    $('course-firmware').textContent = FIRMWARE_NAMES[c.firmware];
    $('course-about').textContent = c.about;
    const pose = c.firmware === 'pose-tracking';
    this.drawButtons(pose ? 'base-station' : 'stream');
    const active = pose ? c.baseStationMode : c.mode;
    for (const b of /** @type {HTMLButtonElement[]} */ ([...$('course-modes').children])) b.classList.toggle('active', Number(b.dataset.digit) === active);
    const mode = pose
      ? `base station ${c.baseStationMode === null ? '—' : BASE_STATION_MODES[c.baseStationMode]}`
      : `mode ${c.mode ?? '—'} ${c.modeName ?? ''}${c.autoSelects > 0 ? ` (selected by the bridge: the board booted in INFO)` : ''}`;
    $('course-mode').textContent = mode;
    $('course-info').textContent = pose
      ? ''
      : `INFO lines: reads/s ${c.readsPerSec ?? '—'} · gyro bias ${triple(c.gyrBias, 3)} °/s (var ${triple(c.gyrVar, 4)}) · accel mean ${triple(c.accBias, 2)} m/s² (var ${triple(c.accVar, 3)})`;
    const lines = Object.entries(c.pose ?? {}).map(([k, v]) => `${k} ${Array.isArray(v) ? v.join(' ') : ''}`);
    $('course-pose').textContent = lines.join(' · ');
    $('course-pose').hidden = lines.length === 0;
    $('course-message').textContent = c.lastMessage ?? '';
  }
}
