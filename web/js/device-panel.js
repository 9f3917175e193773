/**
 * The Device panel (docs/websocket.md, docs/protocol.md): what the board says about itself (the
 * info frame: firmware version, sensors, ranges, rate, INT or polling), the link (handshake,
 * protocol version, an unknown one), the sample rate and range controls (setRate / setRanges)
 * with the device's ack or the refusal, start/stop streaming, the health counters, the clipping
 * chip in the status bar, and the README's "Nothing moves?" checklist (served by the bridge).
 * Shown for our binary firmware; a course board has its own panel.
 */
import { withPrefix } from './log-panel.js';

/** @typedef {import('./ws-client.js').BridgeSocket} BridgeSocket */
/** @typedef {import('./log-panel.js').LogPanel} LogPanel */
/** @typedef {import('./wire.js').StatusMessage} StatusMessage */

const $ = (/** @type {string} */ id) => /** @type {any} */ (document.getElementById(id));

// Info frame status bits (docs/protocol.md, 0x02 Info).
const STATUS_STREAMING = 0x01;
const STATUS_IMU_OK = 0x04;
const STATUS_MAG_16BIT = 0x08;
const STATUS_INT_POLLING = 0x10;
const SETUP_NAMES = ['done', 'I2C bus stuck', 'no MPU at 0x68', 'wrong chip', 'set-up error'];
const CHIPS = /** @type {Record<number, string>} */ ({ 0x71: 'MPU-9250', 0x73: 'MPU-9255', 0x70: 'MPU-6500 (no magnetometer)' });

const LINK_TEXT = /** @type {Record<string, string>} */ ({
  idle: 'port not open',
  handshake: 'asking the device for its info frame…',
  ready: 'ready',
  no_reply: 'no info frame after REQUEST_INFO',
  unsupported: 'unknown protocol version: nothing converted',
  read_only: 'replay: the recording takes no commands',
  text: 'course text firmware: see the course panel',
});

/** @param {number} v */
const hex = (v) => `0x${v.toString(16).padStart(2, '0')}`;

/**
 * One line about the sensors of an info frame.
 * @param {NonNullable<StatusMessage['device']>} d
 */
export function sensorText(d) {
  const mpu = d.whoAmI === 0 ? 'no MPU answered' : `${CHIPS[d.whoAmI] ?? 'unknown chip'} (WHO_AM_I ${hex(d.whoAmI)})`;
  const mag = d.magWia === 0 ? 'no AK8963' : `AK8963 (WIA ${hex(d.magWia)}) ${d.status & STATUS_MAG_16BIT ? '16-bit' : '14-bit'} ${d.magRateHz} Hz`;
  return `${mpu} · ${mag}`;
}

/**
 * The device's state in a few words: streaming or stopped, INT or polling, set-up problems.
 * @param {NonNullable<StatusMessage['device']>} d
 */
export function stateText(d) {
  const setup = d.status >> 5;
  if (!(d.status & STATUS_IMU_OK)) return `IMU not set up: ${SETUP_NAMES[setup] ?? `set-up state ${setup}`} (retrying)`;
  const stream = d.status & STATUS_STREAMING ? 'streaming' : 'stopped';
  return `${stream} · ${d.status & STATUS_INT_POLLING ? 'polling INT_STATUS (INT pin not firing)' : 'data-ready on INT'}`;
}

export class DevicePanel {
  /**
   * @param {BridgeSocket} socket
   * @param {LogPanel} log
   */
  constructor(socket, log) {
    this.socket = socket;
    this.log = log;
    /** @type {StatusMessage['device']} */
    this.device = null;
    /** The rate/range inputs follow the device until the user edits them. */
    this.edited = false;
    $('btn-device-rate').addEventListener('click', () => this.setRate());
    $('btn-device-ranges').addEventListener('click', () => this.setRanges());
    $('btn-device-stream').addEventListener('click', () => this.toggleStream());
    for (const id of ['device-rate', 'device-gyro-fs', 'device-accel-fs']) $(id).addEventListener('input', () => (this.edited = true));
  }

  async setRate() {
    const rateHz = Number($('device-rate').value);
    await this.command($('btn-device-rate'), 'setRate', { rateHz });
  }

  async setRanges() {
    const gyroFsDps = /** @type {250 | 500 | 1000 | 2000} */ (Number($('device-gyro-fs').value));
    const accelFsG = /** @type {2 | 4 | 8 | 16} */ (Number($('device-accel-fs').value));
    await this.command($('btn-device-ranges'), 'setRanges', { gyroFsDps, accelFsG });
  }

  async toggleStream() {
    const streaming = this.device !== null && (this.device.status & STATUS_STREAMING) !== 0;
    await this.command($('btn-device-stream'), streaming ? 'deviceStop' : 'deviceStart', {});
  }

  /**
   * Sends a device command and shows its ack (and the configuration the info frame after it
   * reports) or why it was refused.
   * @template {'setRate' | 'setRanges' | 'deviceStart' | 'deviceStop'} K
   * @param {HTMLButtonElement} button
   * @param {K} cmd
   * @param {import('./wire.js').CommandArgs<K>} args
   */
  async command(button, cmd, args) {
    button.disabled = true;
    const out = $('device-ack');
    out.className = 'note';
    out.textContent = `${cmd}: waiting for the device…`;
    const reply = await this.socket.send(cmd, args);
    button.disabled = false;
    if (!reply.ok) {
      out.className = 'note err';
      out.textContent = `${cmd} refused: ${reply.error.message} (${reply.error.code})`;
      this.log.add('error', withPrefix(cmd, reply.error.message), reply.error.code);
      return;
    }
    const { ack, info } = /** @type {{ ack: { cmd: string, status: string }, info: StatusMessage['device'] }} */ (reply.result);
    this.edited = false;
    out.className = 'note ok';
    out.textContent = `${ack.cmd}: ${ack.status}${info ? ` · now ${info.rateHz} Hz, ±${info.gyroFsDps} °/s, ±${info.accelFsG} g, ${info.status & STATUS_STREAMING ? 'streaming' : 'stopped'}` : ' (no info frame followed)'}`;
    if (info) this.showDevice(info);
  }

  /** @param {NonNullable<StatusMessage['device']>} d */
  showDevice(d) {
    this.device = d;
    $('device-fw').textContent = `firmware ${d.fw.join('.')} · protocol ${d.protocol}`;
    $('device-sensors').textContent = sensorText(d);
    $('device-config').textContent = `±${d.gyroFsDps} °/s · ±${d.accelFsG} g · DLPF ${d.dlpfCfg} · ${d.rateHz} Hz`;
    $('device-state').textContent = stateText(d);
    $('device-state').className = d.status & STATUS_IMU_OK && !(d.status & STATUS_INT_POLLING) ? 'note' : 'note err';
    $('btn-device-stream').textContent = d.status & STATUS_STREAMING ? 'Stop streaming' : 'Start streaming';
    if (!this.edited && document.activeElement?.closest('#panel-device') == null) {
      $('device-rate').value = String(d.rateHz);
      $('device-gyro-fs').value = String(d.gyroFsDps);
      $('device-accel-fs').value = String(d.accelFsG);
    }
  }

  /** @param {StatusMessage} st */
  setStatus(st) {
    // A course board's text stream has its own panel; nothing here applies to it.
    $('panel-device').hidden = st.stream === 'text';
    this.showClip(st.clip);
    if (st.stream === 'text') return;
    const link = st.link;
    const known = `bridge knows protocol ${link.supported.join(', ')}`;
    $('device-link').textContent = `link: ${LINK_TEXT[link.state] ?? link.state}${link.protocol !== null ? ` · device protocol ${link.protocol}` : ''} · ${known}`;
    $('device-link').className = link.error ? 'note err' : 'note';
    $('device-link').title = link.error ? `${link.error.code}: ${link.error.message}` : '';
    if (link.unsupportedDevice) {
      $('device-fw').textContent = `firmware ${link.unsupportedDevice.fw.join('.')} · protocol ${link.unsupportedDevice.protocol} (not known to this bridge)`;
    }
    if (st.device) this.showDevice(st.device);
    const writable = link.state === 'ready' || link.state === 'no_reply';
    for (const id of ['btn-device-rate', 'btn-device-ranges', 'btn-device-stream']) $(id).toggleAttribute('aria-disabled', !writable);
    $('device-controls').classList.toggle('inactive', !writable);
    $('device-measured').textContent = `measured ${st.rateHz.toFixed(1)} Hz`;
    this.showCounters(st);
  }

  /** @param {StatusMessage} st */
  showCounters(st) {
    const c = st.counters;
    const d = st.device;
    /** @type {Array<[string, number, string]>} */
    const rows = [
      ['seq gaps', c.lost, 'samples missing from the sequence numbers'],
      ['overrun', c.overrunFlags, `samples flagged OVERRUN${d ? `; the device counts ${d.overruns} dropped since start-up` : ''}`],
      ['I2C errors', c.i2cErrors, `samples flagged I2C_ERROR (skipped, not integrated)${d ? `; the device counts ${d.i2cErrors} failed transfers` : ''}`],
      ['duplicates', c.duplicates, 'frames whose seq repeated the previous one (dropped)'],
      ['resets', c.resets, 'device resets seen in the sequence'],
      ['CRC errors', c.crcErrors, 'frames dropped for a bad checksum'],
    ];
    const host = $('device-counters');
    if (host.children.length !== rows.length * 2) {
      host.replaceChildren(
        ...rows.flatMap(([name]) => {
          const k = document.createElement('span');
          k.textContent = name;
          const v = document.createElement('span');
          v.className = 'v';
          v.dataset.counter = name;
          return [k, v];
        }),
      );
    }
    rows.forEach(([, value, title], i) => {
      const v = host.children[2 * i + 1];
      const text = String(value);
      if (v.textContent !== text) v.textContent = text;
      v.classList.toggle('warn', value > 0);
      v.title = title;
    });
  }

  /** @param {StatusMessage['clip']} clip */
  showClip(clip) {
    const chip = $('st-clip');
    chip.hidden = !clip.active;
    if (clip.active) chip.querySelector('.v').textContent = clip.axes.join(', ');
  }
}
