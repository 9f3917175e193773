/** Builds the `status` message of docs/websocket.md from a snapshot of the pipeline. */
import type { SourceStatus } from '../sources/byte-source.js';
import type { InfoFrame } from '../protocol/frames.js';
import type { DecoderCounters } from '../protocol/frame-decoder.js';
import type { SessionCounters } from './device-session.js';
import type { RecordingState } from './recorder.js';
import type { ReplayState } from './replay-control.js';
import type { CourseBoardStatus } from './course-board-control.js';
import type { LinkStatus } from './device-link.js';

/** Everything the status message is made of. */
export interface StatusSnapshot {
  source: SourceStatus;
  stream: 'binary' | 'text' | null;
  device: InfoFrame | null;
  rateHz: number;
  counters: SessionCounters;
  droppedMessages: number;
  clients: number;
  recording: RecordingState;
  replay: ReplayState | null;
  filter: { name: string; params: object };
  predict: { enabled: boolean; horizon_ms: number };
  calibration: object | null;
  /** A course board's firmware, mode and INFO lines (text stream only), else null. */
  course?: CourseBoardStatus | null;
  link: LinkStatus;
  /** Clipping: axes clipped within the last second (names like `acc x`), and whether any did. */
  clip: { active: boolean; axes: string[] };
  /** The unknown-version info frame that stopped conversion, or null. */
  unsupportedDevice: { protocol: number; fw: [number, number, number] } | null;
}

/** The `status` message. */
export interface StatusMessage {
  type: 'status';
  source: { kind: string; name: string; state: string; error?: { code: string; message: string }; reconnects: number };
  stream: 'binary' | 'text' | null;
  device: Omit<InfoFrame, 'kind'> | null;
  /** The device link: handshake state, protocol version, latest ack (docs/websocket.md). */
  link: LinkStatus & { unsupported_device: { protocol: number; fw: [number, number, number] } | null };
  /** Axes at full scale within the last second. */
  clip: { active: boolean; axes: string[] };
  rate_hz: number;
  counters: DecoderCounters & {
    /** Device clock steps replaced by the nominal period (IMU_ERR_TIME_JUMP). */
    time_jumps: number;
    dropped_messages: number;
    /** Course text stream: records parsed and lines not understood. */
    text_records: number;
    text_bad_lines: number;
    /** Sample frames dropped as duplicates (seq repeated). */
    duplicates: number;
    /** Samples the device flagged I2C_ERROR (not integrated). */
    i2c_errors: number;
    /** Samples the device flagged OVERRUN. */
    overrun_flags: number;
    /** Samples with an axis at full scale. */
    clipped: number;
    /** Samples held until the info frame came. */
    held: number;
    /** Samples dropped: no info frame in time (hold buffer full). */
    no_info: number;
    /** Samples dropped: unknown protocol version. */
    unsupported: number;
  };
  clients: number;
  recording: RecordingState;
  replay: ReplayState | null;
  filter: { name: string; params: object };
  predict: { enabled: boolean; horizon_ms: number };
  calibration: object | null;
  /** Course text stream: what the board runs and shows (docs/websocket.md), else null. */
  course: CourseBoardStatus | null;
}

/** The message for `s` (pure). */
export function buildStatus(s: StatusSnapshot): StatusMessage {
  const c = s.counters;
  let device: Omit<InfoFrame, 'kind'> | null = null;
  if (s.device !== null) {
    const { kind: _kind, ...rest } = s.device;
    device = rest;
  }
  return {
    type: 'status',
    source: {
      kind: s.source.kind,
      name: s.source.name,
      state: s.source.state,
      ...(s.source.error ? { error: s.source.error } : {}),
      reconnects: s.source.reconnects,
    },
    stream: s.stream,
    device,
    link: { ...s.link, unsupported_device: s.unsupportedDevice },
    clip: s.clip,
    rate_hz: Math.round(s.rateHz * 10) / 10,
    counters: {
      bytes: c.bytes,
      frames: c.frames,
      samples: c.samples,
      crc_errors: c.crc_errors,
      resyncs: c.resyncs,
      bad_frames: c.bad_frames,
      lost: c.lost,
      resets: c.resets,
      time_jumps: c.time_jumps,
      dropped_messages: s.droppedMessages,
      text_records: c.text_records,
      text_bad_lines: c.text_bad_lines,
      duplicates: c.duplicates,
      i2c_errors: c.i2c_errors,
      overrun_flags: c.overrun_flags,
      clipped: c.clipped,
      held: c.held,
      no_info: c.no_info,
      unsupported: c.unsupported,
    },
    clients: s.clients,
    recording: s.recording,
    replay: s.replay,
    filter: s.filter,
    predict: s.predict,
    calibration: s.calibration,
    course: s.course ?? null,
  };
}
