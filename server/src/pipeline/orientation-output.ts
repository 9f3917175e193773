/** The seam for consumers of the main filter's orientation beyond the WebSocket page (opentrack, SlimeVR, the library API). */
import type { OutputStatus } from '../contract/ws-messages.js';
import type { Quat } from '../math/quat.js';
import type { Vec3 } from '../math/vec3.js';
import type { DeviceId } from '../contract/ws-messages.js';

/** One main-filter estimate, handed to every output per sample. The object is reused: copy what you keep. */
export interface OrientationUpdate {
  /** The device the sample came from (`usb:SERIAL`, `port:PATH`, …). */
  deviceId: DeviceId;
  /** Device sequence number of the sample. */
  seq: number;
  /** Device time of the sample, µs (u32, wraps). */
  tUs: number;
  /** Host receive time of the sample, ms (the pipeline's clock). */
  hostMs: number;
  /** Main filter's sensor-to-earth (ENU) quaternion `[w, x, y, z]`. */
  q: Readonly<Quat>;
  /** Bias-free body rate, rad/s, sensor frame. */
  rate: Readonly<Vec3>;
  /** Calibrated specific force, m/s², sensor frame (zeros for a course text stream, which has none). */
  acc?: Readonly<Vec3>;
  /** Time since the previous sample, s (0 for a course text stream). */
  dt?: number;
  /** Predicted orientation when prediction is on, else the same as `q`. */
  qOut: Readonly<Quat>;
  /** Prediction horizon in use, ms (0 when prediction is off). */
  predictMs: number;
}

/** A consumer of {@link OrientationUpdate}s; `update` runs on the sample path, so it must be cheap and must not throw. */
export interface OrientationOutput {
  /** Called once per fused sample. */
  update(u: Readonly<OrientationUpdate>): void;
  /** Its entry in `status.outputs`. */
  status(): OutputStatus;
  /** Heading reset requested by the user ("recenter"). */
  recenter?(): void;
  /** Releases sockets; idempotent. */
  close(): Promise<void>;
}
