/** Validation of page-to-server messages (docs/websocket.md, "Page to server"); hand-written, no deps. */
import type { ImuErrorCode } from '../errors.js';
import { ACCEL_RANGES_G, DEVICE_RATE_MAX_HZ, DEVICE_RATE_MIN_HZ, GYRO_RANGES_DPS } from '../protocol/frames.js';

/** A validated command. */
export type Command =
  | { cmd: 'get_status' }
  | { cmd: 'set_filter'; name: string }
  | { cmd: 'set_params'; filter?: string; params: Record<string, unknown> }
  | { cmd: 'set_compare'; filters: string[] }
  | { cmd: 'set_predict'; enabled: boolean; horizon_ms?: number }
  | { cmd: 'reset_filter' }
  | { cmd: 'estimate_bias'; seconds: number }
  | { cmd: 'record_start'; name?: string }
  | { cmd: 'record_stop' }
  | { cmd: 'replay_pause' }
  | { cmd: 'replay_resume' }
  | { cmd: 'replay_speed'; speed: number }
  | { cmd: 'mag_cal_start' }
  | { cmd: 'mag_cal_stop' }
  | { cmd: 'device_start' }
  | { cmd: 'device_stop' }
  | { cmd: 'device_info' }
  | { cmd: 'set_rate'; rate_hz: number }
  | { cmd: 'set_ranges'; gyro_fs_dps: number; accel_fs_g: number }
  /** A key for a course-firmware board: stream mode digit, `r` reset, `b` bias. */
  | { cmd: 'course_key'; key: CourseKey };

/** Keys a page may send to a course-firmware board (stream mode digits, reset, bias). */
export const COURSE_KEYS = Object.freeze(['0', '1', '2', '3', '4', '5', 'r', 'b'] as const);
export type CourseKey = (typeof COURSE_KEYS)[number];

/** Every command name. */
export type CommandName = Command['cmd'];

/** The id a client gave its command (echoed in the reply). */
export type CommandId = string | number | null;

/** Result of parsing one client message. */
export type ParsedMessage =
  | { ok: true; id: CommandId; command: Command }
  | { ok: false; id: CommandId; code: Extract<ImuErrorCode, 'IMU_ERR_BAD_MESSAGE' | 'IMU_ERR_UNKNOWN_COMMAND'>; message: string };

/** Largest accepted message, bytes (also the ws `maxPayload`). */
export const MAX_MESSAGE_BYTES = 4096;
/** Largest `set_compare` list. */
export const MAX_COMPARE = 6;
/** Recording names: file name only. */
export const RECORD_NAME_RE = /^[A-Za-z0-9._-]{1,64}$/;
const FILTER_NAME_RE = /^[A-Za-z0-9_-]{1,32}$/;
const PARAM_NAME_RE = /^[A-Za-z][A-Za-z0-9_]{0,63}$/;
const MAX_PARAMS = 32;

type ArgSpec = (args: Record<string, unknown>) => Command;

class Bad extends Error {}

function noArgs(
  cmd: 'get_status' | 'reset_filter' | 'record_stop' | 'replay_pause' | 'replay_resume' | 'mag_cal_start' | 'mag_cal_stop' | 'device_start' | 'device_stop' | 'device_info',
): ArgSpec {
  return (a) => {
    allowKeys(a, []);
    return { cmd };
  };
}

function allowKeys(a: Record<string, unknown>, keys: string[]): void {
  for (const k of Object.keys(a)) if (!keys.includes(k)) throw new Bad(`unknown argument '${k}'${keys.length ? ` (allowed: ${keys.join(', ')})` : ' (takes none)'}`);
}

function num(a: Record<string, unknown>, key: string, min: number, max: number, dflt?: number): number {
  const v = a[key];
  if (v === undefined && dflt !== undefined) return dflt;
  if (typeof v !== 'number' || !Number.isFinite(v)) throw new Bad(`argument '${key}' must be a number`);
  if (v < min || v > max) throw new Bad(`argument '${key}' must be in ${min}..${max}, got ${v}`);
  return v;
}

function filterName(v: unknown, key: string): string {
  if (typeof v !== 'string' || !FILTER_NAME_RE.test(v)) throw new Bad(`argument '${key}' must be a filter name`);
  return v;
}

const SPECS: Readonly<Record<CommandName, ArgSpec>> = Object.freeze({
  get_status: noArgs('get_status'),
  reset_filter: noArgs('reset_filter'),
  record_stop: noArgs('record_stop'),
  replay_pause: noArgs('replay_pause'),
  replay_resume: noArgs('replay_resume'),
  mag_cal_start: noArgs('mag_cal_start'),
  mag_cal_stop: noArgs('mag_cal_stop'),
  device_start: noArgs('device_start'),
  device_stop: noArgs('device_stop'),
  device_info: noArgs('device_info'),
  set_rate: (a) => {
    allowKeys(a, ['rate_hz']);
    const r = num(a, 'rate_hz', DEVICE_RATE_MIN_HZ, DEVICE_RATE_MAX_HZ);
    if (!Number.isInteger(r)) throw new Bad("argument 'rate_hz' must be an integer");
    return { cmd: 'set_rate', rate_hz: r };
  },
  set_ranges: (a) => {
    allowKeys(a, ['gyro_fs_dps', 'accel_fs_g']);
    const g = a.gyro_fs_dps, acc = a.accel_fs_g;
    if (typeof g !== 'number' || !GYRO_RANGES_DPS.includes(g)) throw new Bad(`argument 'gyro_fs_dps' must be one of ${GYRO_RANGES_DPS.join(', ')}`);
    if (typeof acc !== 'number' || !ACCEL_RANGES_G.includes(acc)) throw new Bad(`argument 'accel_fs_g' must be one of ${ACCEL_RANGES_G.join(', ')}`);
    return { cmd: 'set_ranges', gyro_fs_dps: g, accel_fs_g: acc };
  },
  set_filter: (a) => {
    allowKeys(a, ['name']);
    return { cmd: 'set_filter', name: filterName(a.name, 'name') };
  },
  set_params: (a) => {
    allowKeys(a, ['filter', 'params']);
    const p = a.params;
    if (!isPlainObject(p)) throw new Bad("argument 'params' must be an object");
    const keys = Object.keys(p);
    if (keys.length === 0 || keys.length > MAX_PARAMS) throw new Bad(`argument 'params' must have 1..${MAX_PARAMS} entries`);
    for (const k of keys) {
      if (!PARAM_NAME_RE.test(k)) throw new Bad(`parameter name '${k.slice(0, 40)}' is not valid`);
      const v = p[k];
      const okValue = typeof v === 'boolean' || (typeof v === 'number' && Number.isFinite(v)) || (typeof v === 'string' && v.length <= 64);
      if (!okValue) throw new Bad(`parameter '${k}' must be a finite number, a boolean or a short string`);
    }
    const cmd: Command = { cmd: 'set_params', params: { ...p } };
    if (a.filter !== undefined) cmd.filter = filterName(a.filter, 'filter');
    return cmd;
  },
  set_compare: (a) => {
    allowKeys(a, ['filters']);
    const f = a.filters;
    if (!Array.isArray(f) || f.length > MAX_COMPARE) throw new Bad(`argument 'filters' must be a list of at most ${MAX_COMPARE} filter names`);
    const names = f.map((x, i) => filterName(x, `filters[${i}]`));
    if (new Set(names).size !== names.length) throw new Bad("argument 'filters' lists a filter twice");
    return { cmd: 'set_compare', filters: names };
  },
  set_predict: (a) => {
    allowKeys(a, ['enabled', 'horizon_ms']);
    if (typeof a.enabled !== 'boolean') throw new Bad("argument 'enabled' must be true or false");
    const cmd: Command = { cmd: 'set_predict', enabled: a.enabled };
    if (a.horizon_ms !== undefined) cmd.horizon_ms = num(a, 'horizon_ms', 0, 100);
    return cmd;
  },
  estimate_bias: (a) => {
    allowKeys(a, ['seconds']);
    return { cmd: 'estimate_bias', seconds: num(a, 'seconds', 0.5, 10, 2) };
  },
  record_start: (a) => {
    allowKeys(a, ['name']);
    if (a.name === undefined) return { cmd: 'record_start' };
    if (typeof a.name !== 'string' || !RECORD_NAME_RE.test(a.name) || a.name.startsWith('.')) {
      throw new Bad("argument 'name' must be a file name of 1..64 characters [A-Za-z0-9._-], not starting with '.'");
    }
    return { cmd: 'record_start', name: a.name };
  },
  course_key: (a) => {
    allowKeys(a, ['key']);
    if (typeof a.key !== 'string' || !(COURSE_KEYS as readonly string[]).includes(a.key)) throw new Bad(`argument 'key' must be one of ${COURSE_KEYS.join(' ')}`);
    return { cmd: 'course_key', key: a.key as CourseKey };
  },
  replay_speed: (a) => {
    allowKeys(a, ['speed']);
    return { cmd: 'replay_speed', speed: num(a, 'speed', 0.1, 10) };
  },
});

function isPlainObject(v: unknown): v is Record<string, unknown> {
  return typeof v === 'object' && v !== null && !Array.isArray(v) && Object.getPrototypeOf(v) === Object.prototype;
}

/** True when `name` is a known command. */
export function isCommandName(name: string): name is CommandName {
  return Object.prototype.hasOwnProperty.call(SPECS, name);
}

/** Parses and validates one message (text as received). Never throws. */
export function parseClientMessage(text: string): ParsedMessage {
  if (Buffer.byteLength(text, 'utf8') > MAX_MESSAGE_BYTES) return bad(null, `message longer than ${MAX_MESSAGE_BYTES} bytes`);
  let msg: unknown;
  try {
    msg = JSON.parse(text);
  } catch {
    return bad(null, 'message is not valid JSON');
  }
  if (!isPlainObject(msg)) return bad(null, 'message must be a JSON object');
  const rawId = msg.id;
  const idOk = (typeof rawId === 'string' && rawId.length <= 64) || (typeof rawId === 'number' && Number.isFinite(rawId));
  const id: CommandId = idOk ? (rawId as string | number) : null;
  if (msg.type !== 'cmd') return bad(id, "field 'type' must be \"cmd\"");
  if (!idOk) return bad(null, "field 'id' must be a string (≤ 64 chars) or a finite number");
  for (const k of Object.keys(msg)) if (k !== 'type' && k !== 'id' && k !== 'cmd' && k !== 'args') return bad(id, `unknown field '${k.slice(0, 40)}'`);
  if (typeof msg.cmd !== 'string') return bad(id, "field 'cmd' must be a string");
  if (!isCommandName(msg.cmd)) {
    return { ok: false, id, code: 'IMU_ERR_UNKNOWN_COMMAND', message: `unknown command '${msg.cmd.slice(0, 40)}'` };
  }
  const args = msg.args === undefined ? {} : msg.args;
  if (!isPlainObject(args)) return bad(id, "field 'args' must be an object");
  try {
    const command = SPECS[msg.cmd](args);
    return { ok: true, id, command };
  } catch (err) {
    if (err instanceof Bad) return bad(id, `${msg.cmd}: ${err.message}`);
    throw err;
  }
}

function bad(id: CommandId, message: string): ParsedMessage {
  return { ok: false, id, code: 'IMU_ERR_BAD_MESSAGE', message };
}
