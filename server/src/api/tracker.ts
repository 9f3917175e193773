/**
 * The tracker for a Node program: one source through the same decoder, calibration and filters as
 * `imu-bridge serve`, no HTTP server. `openTracker({ replay: 'rec.dump' }).on('orientation', …)`.
 */
import { EventEmitter } from 'node:events';
import { ImuError, type ImuErrorCode } from '../errors.js';
import { listFilters } from '../fusion/filter-registry.js';
import { quatToEulerZYX, type Quat } from '../math/quat.js';
import type { Vec3 } from '../math/vec3.js';
import type { OrientationOutput, OrientationUpdate } from '../pipeline/orientation-output.js';
import { Pipeline, type MessageSink } from '../pipeline/pipeline.js';
import type { ByteSource, SourceStatus } from '../sources/byte-source.js';
import { ReplaySource } from '../sources/replay-source.js';
import { SerialSource } from '../sources/serial-source.js';
import { SyntheticSource } from '../sources/synthetic-source.js';

/** Options of {@link openTracker}: exactly one of `port`, `serialNumber`, `replay`, `simulate`, `source`, or none for the first Teensy found. */
export interface TrackerOptions {
  /** Serial device path (`/dev/ttyACM0`, `COM4`). */
  port?: string;
  /** USB serial number of the Teensy to use. */
  serialNumber?: string;
  /** A recorded dump (from `imu-bridge record` or the page) to replay in real time. */
  replay?: string;
  /** Replay speed factor 0.1..10; default 1. */
  speed?: number;
  /** Replay: start again at the end; default false. */
  loop?: boolean;
  /** The synthetic 1 kHz device (exact ground truth, full decode path). */
  simulate?: boolean;
  /** Any other byte source. */
  source?: ByteSource;
  /** Main filter name (see `listFilters()`); default `vqf`. */
  filter?: string;
  /** Use the magnetometer; default true. */
  useMag?: boolean;
  /** Measure the gyro bias at start-up while still; default true. */
  startupBias?: boolean;
  /** Prediction horizon, ms (0 = off); default 0. */
  predictMs?: number;
}

/** One fused estimate. */
export interface OrientationEvent {
  /** Device sequence number. */
  seq: number;
  /** Device time, µs (u32, wraps). */
  tUs: number;
  /** Host receive time, ms since the epoch. */
  hostMs: number;
  /** Sensor-to-earth (ENU) quaternion `[w, x, y, z]`, predicted when `predictMs` > 0. */
  q: Quat;
  /** Yaw, pitch, roll of `q` in degrees: intrinsic z-y'-x'' about ENU up (yaw counter-clockwise from east), then the sensor's y and x. */
  eulerDeg: { yaw: number; pitch: number; roll: number };
  /** Bias-free body rate, rad/s, sensor frame. */
  rate: Vec3;
}

/** Events of {@link Tracker}. */
export interface TrackerEvents {
  orientation: [OrientationEvent];
  status: [SourceStatus];
  log: [{ level: 'info' | 'warn' | 'error'; message: string; code?: ImuErrorCode }];
  end: [];
}

const RAD_TO_DEG = 180 / Math.PI;

/** A running tracker; stop it with {@link Tracker.close}. */
export class Tracker extends EventEmitter<TrackerEvents> {
  /** The pipeline inside (its `bank`, `calibration` and `recorder` are there for advanced use). */
  readonly pipeline: Pipeline;
  private readonly euler: Vec3 = [0, 0, 0];
  private closed: Promise<void> | null = null;
  /** Orientations handed to the listeners. */
  private updates = 0;

  /** Use {@link openTracker}. */
  constructor(readonly source: ByteSource, options: TrackerOptions) {
    super();
    // Only the options given: an explicit `undefined` would override the pipeline's defaults.
    const given = Object.fromEntries(Object.entries({ filter: options.filter, useMag: options.useMag, startupBias: options.startupBias }).filter(([, v]) => v !== undefined));
    this.pipeline = new Pipeline(source, {
      ...given,
      log: (level, message, code) => {
        if (this.listenerCount('log') > 0) this.emit('log', code === undefined ? { level, message } : { level, message, code });
      },
    });
    if ((options.predictMs ?? 0) > 0) this.pipeline.command({ cmd: 'setPredict', enabled: true, horizonMs: options.predictMs });
    const output: OrientationOutput = {
      update: (u) => this.onUpdate(u),
      status: () => ({ kind: 'api', target: 'this process', state: 'subscribed', sent: this.updates, errors: 0, lastError: null, recenters: false }),
      close: async () => undefined,
    };
    this.pipeline.addOutput(output);
    source.on('status', (s: SourceStatus) => this.emit('status', s));
    source.on('end', () => this.emit('end'));
    const sink: MessageSink = { broadcastDroppable: () => undefined, broadcast: () => undefined, clientCount: 0, droppedMessages: 0 };
    this.pipeline.start(sink);
  }

  /** Stops the source and the pipeline (a running recording is closed). Idempotent. */
  close(): Promise<void> {
    return (this.closed ??= this.pipeline.stop());
  }

  private onUpdate(u: Readonly<OrientationUpdate>): void {
    if (this.listenerCount('orientation') === 0) return;
    this.updates++;
    const e = quatToEulerZYX(u.qOut, this.euler);
    this.emit('orientation', {
      seq: u.seq,
      tUs: u.tUs,
      hostMs: u.hostMs,
      q: [u.qOut[0], u.qOut[1], u.qOut[2], u.qOut[3]],
      eulerDeg: { yaw: e[0] * RAD_TO_DEG, pitch: e[1] * RAD_TO_DEG, roll: e[2] * RAD_TO_DEG },
      rate: [u.rate[0], u.rate[1], u.rate[2]],
    });
  }
}

/** Opens a source and starts fusing; listen for `'orientation'`. Throws `IMU_ERR_BAD_OPTION` for contradictory or invalid options. */
export function openTracker(options: TrackerOptions = {}): Tracker {
  const chosen = (['port', 'serialNumber', 'replay', 'simulate', 'source'] as const).filter((k) => options[k] !== undefined && options[k] !== false);
  if (chosen.length > 1) throw new ImuError('IMU_ERR_BAD_OPTION', `option '${chosen[1]}': choose one source, got ${chosen.join(' and ')}`, { option: chosen[1] });
  if (options.filter !== undefined && !listFilters().some((f) => f.name === options.filter)) {
    throw new ImuError('IMU_ERR_BAD_OPTION', `option 'filter': unknown filter '${options.filter}' (valid: ${listFilters().map((f) => f.name).join(', ')})`, { option: 'filter' });
  }
  const p = options.predictMs ?? 0;
  if (!(Number.isFinite(p) && p >= 0 && p <= 200)) throw new ImuError('IMU_ERR_BAD_OPTION', `option 'predictMs': ${p} is outside 0..200 ms`, { option: 'predictMs' });
  let source: ByteSource;
  if (options.source !== undefined) source = options.source;
  else if (options.replay !== undefined) source = new ReplaySource({ path: options.replay, speed: options.speed ?? 1, loop: options.loop ?? false });
  else if (options.simulate === true) source = new SyntheticSource();
  else if (options.port !== undefined) source = new SerialSource({ path: options.port });
  else source = new SerialSource(options.serialNumber !== undefined ? { serialNumber: options.serialNumber } : {});
  return new Tracker(source, options);
}
