/**
 * Source bytes → SI samples for one device stream: binary/text detection, frame decoding, unit
 * conversion with the latest info frame (samples before it held, unknown protocol versions
 * refused, I2C_ERROR samples skipped: `UnitConverter.push`), device log and ack frames, device
 * resets (seq restart: the clock starts over), replay loops (a quiet restart); course text records
 * are handed on as they are.
 */
import type { ImuErrorCode } from '../errors.js';
import type { ImuSample } from '../sample.js';
import { emptyCounters, type DecoderCounters, type DecoderWarning } from '../protocol/frame-decoder.js';
import { StreamDemux, type StreamKind } from '../protocol/stream-detector.js';
import type { TextRecord } from '../protocol/text-stream-parser.js';
import { LOG_ERROR, LOG_WARNING, type AckFrame, type DeviceFrame, type InfoFrame, type UnknownInfoFrame } from '../protocol/frames.js';
import { UnitConverter, type ConverterWarning } from '../protocol/unit-converter.js';
import type { LogLevel } from '../contract/ws-messages.js';

/** Callbacks of a {@link DeviceSession}. */
interface DeviceSessionHandlers {
  /** A converted sample; the object is reused, valid only during the call. */
  sample(s: ImuSample): void;
  /** Every info frame; `changed` when its configuration differs from the previous one. */
  info(info: InfoFrame, changed: boolean): void;
  /** Decode problems (already throttled by the caller if needed), and device log frames unless {@link deviceLog} is given. */
  log(level: LogLevel, message: string, code?: ImuErrorCode): void;
  /** A device log frame's line (`device: TEXT`), for a caller that budgets them apart from its own lines. */
  deviceLog?(level: LogLevel, message: string): void;
  /** The device was reset (seq went backwards). */
  reset(): void;
  /** A course text-stream record. */
  text(r: TextRecord): void;
  /** Every non-blank line of a course text stream, as received (trimmed), for relaying. */
  line?(text: string): void;
  /** The stream was recognised (or changed kind). */
  kind(k: StreamKind): void;
  /** An ack frame (answer to a host command). */
  ack?(a: AckFrame): void;
  /** An info frame of a protocol version this bridge does not know (nothing is converted now). */
  unsupported?(f: UnknownInfoFrame): void;
}

/** Decoder counters plus conversion drops. */
export interface SessionCounters extends DecoderCounters {
  /** Samples the converter could not convert (no info in time, bad values, unknown protocol, I2C_ERROR). */
  unconverted: number;
  /** Samples dropped because no info frame came in time (hold buffer full). */
  no_info: number;
  /** Samples with a non-finite value and info frames out of the sensor's spec, refused. */
  bad_values: number;
  /** Text stream: records parsed, lines not understood. */
  text_records: number;
  text_bad_lines: number;
  /** Device clock steps the converter replaced by the nominal period. */
  time_jumps: number;
  /** Samples held until the info frame came, then converted. */
  held: number;
  /** Samples dropped because the device speaks an unknown protocol version. */
  unsupported: number;
  /** Samples the device flagged I2C_ERROR (not integrated). */
  i2c_errors: number;
  /** Samples the device flagged OVERRUN (it dropped samples before them). */
  overrun_flags: number;
  /** Samples with an axis at full scale. */
  clipped: number;
}

const FRAME_DELIMITER = new Uint8Array([0]);

const LEVELS: Record<number, LogLevel> = { [LOG_WARNING]: 'warn', [LOG_ERROR]: 'error' };

/** One device stream; feed it bytes with {@link push}. */
export class DeviceSession {
  private demux: StreamDemux;
  private readonly converter: UnitConverter;
  private bytes = 0;
  /** Counters of the demuxes replaced by {@link restartStream}. */
  private readonly pastBinary: DecoderCounters = emptyCounters();
  private readonly pastText = { records: 0, badLines: 0 };
  private lastKind: StreamKind | null = null;
  private readonly onFrame = (f: DeviceFrame): void => this.frame(f);
  private readonly onSample = (s: ImuSample): void => this.h.sample(s);

  constructor(private readonly h: DeviceSessionHandlers) {
    this.converter = new UnitConverter({ onWarning: (w) => this.converterWarning(w) });
    this.demux = this.newDemux();
  }

  /** Feeds raw bytes as received. */
  push(chunk: Uint8Array): void {
    this.bytes += chunk.length;
    this.demux.push(chunk);
  }

  /**
   * The port was (re)opened: bytes of a frame cut off by an unplug belong to no later frame. A
   * delimiter ends that partial frame (dropped and counted once) so the first frame after the
   * replug decodes; with nothing pending it is an empty frame, which the decoder ignores.
   */
  portOpened(): void {
    if (this.demux.kind === 'binary') this.demux.push(FRAME_DELIMITER);
    // Behind a reopened port may be another board or a reflashed one: hold samples until its info frame.
    this.converter.expectInfo();
  }

  /**
   * The same stream starts over on purpose (a replay looped): the sequence and clock state are
   * forgotten without a reset warning or count; counters keep adding up, `t` stays monotonic.
   */
  restartStream(): void {
    const b = this.demux.binaryCounters;
    const p = this.pastBinary;
    p.frames += b.frames;
    p.samples += b.samples;
    p.crc_errors += b.crc_errors;
    p.resyncs += b.resyncs;
    p.bad_frames += b.bad_frames;
    p.lost += b.lost;
    p.resets += b.resets;
    p.duplicates += b.duplicates;
    const t = this.demux.textCounters;
    this.pastText.records += t.records;
    this.pastText.badLines += t.unknown + t.malformed + t.too_long;
    this.demux.removeAllListeners();
    this.demux = this.newDemux();
    this.converter.resetClock();
  }

  /** What the device speaks, null until recognised. */
  get stream(): StreamKind | null {
    return this.demux.kind;
  }

  /** The latest info frame in use, or null. */
  get info(): InfoFrame | null {
    return this.converter.info;
  }

  /** The unknown-version info frame that stopped conversion, or null. */
  get unsupportedInfo(): UnknownInfoFrame | null {
    return this.converter.unsupportedInfo;
  }

  /** True while samples are held waiting for an info frame. */
  get awaitingInfo(): boolean {
    return this.converter.heldSamples > 0;
  }

  /** Live counters. */
  counters(): SessionCounters {
    const c = this.converter.counters;
    const t = this.demux.textCounters;
    const b = this.demux.binaryCounters;
    const p = this.pastBinary;
    return {
      bytes: this.bytes,
      frames: p.frames + b.frames,
      samples: p.samples + b.samples,
      crc_errors: p.crc_errors + b.crc_errors,
      resyncs: p.resyncs + b.resyncs,
      bad_frames: p.bad_frames + b.bad_frames,
      lost: p.lost + b.lost,
      resets: p.resets + b.resets,
      duplicates: p.duplicates + b.duplicates,
      unconverted: c.no_info + c.bad_values + c.unsupported + c.i2c_errors,
      time_jumps: c.time_jumps,
      held: c.held,
      no_info: c.no_info,
      bad_values: c.bad_values,
      unsupported: c.unsupported,
      i2c_errors: c.i2c_errors,
      overrun_flags: c.overrun_flags,
      clipped: c.clipped,
      text_records: this.pastText.records + t.records,
      text_bad_lines: this.pastText.badLines + t.unknown + t.malformed + t.too_long,
    };
  }

  private newDemux(): StreamDemux {
    // The converter copies a sample frame it holds, so one reused frame object serves (no allocation per sample).
    const d = new StreamDemux({ reuseSampleFrames: true, onFrame: this.onFrame });
    d.on('warning', (w: DecoderWarning) => this.decoderWarning(w));
    d.on('text', (r: TextRecord) => this.h.text(r));
    const onLine = this.h.line;
    if (onLine) d.on('line', (l: string) => onLine(l));
    // A restarted stream is recognised again; only a change of kind is news.
    d.on('kind', (k: StreamKind) => {
      if (k === this.lastKind) return;
      this.lastKind = k;
      this.h.kind(k);
    });
    return d;
  }

  private frame(f: DeviceFrame): void {
    switch (f.kind) {
      case 'sample':
        this.converter.push(f, this.onSample);
        return;
      case 'info': {
        const prev = this.converter.info;
        // Released held samples go out before the news of the info frame that released them.
        this.converter.push(f, this.onSample);
        if (this.converter.info === f) this.h.info(f, prev === null || !sameConfig(prev, f));
        return;
      }
      case 'info_unknown':
        this.converter.push(f, this.onSample);
        this.h.unsupported?.(f);
        return;
      case 'log':
        (this.h.deviceLog ?? this.h.log)(LEVELS[f.level] ?? 'info', `device: ${f.text}`);
        return;
      case 'ack':
        this.h.ack?.(f);
        return;
    }
  }

  private decoderWarning(w: DecoderWarning): void {
    if (w.code === 'IMU_ERR_DEVICE_RESET') {
      this.converter.resetClock();
      this.h.log('warn', w.message, w.code);
      this.h.reset();
      return;
    }
    this.h.log('warn', w.message, w.code);
  }

  private converterWarning(w: ConverterWarning): void {
    // An unknown protocol stops every conversion: an error, the one line the console and page get for it.
    this.h.log(w.code === 'IMU_ERR_PROTOCOL_VERSION' ? 'error' : 'warn', w.message, w.code);
  }
}

function sameConfig(a: InfoFrame, b: InfoFrame): boolean {
  return (
    a.gyroFsDps === b.gyroFsDps &&
    a.accelFsG === b.accelFsG &&
    a.rateHz === b.rateHz &&
    a.status === b.status &&
    a.magRateHz === b.magRateHz &&
    a.asa[0] === b.asa[0] &&
    a.asa[1] === b.asa[1] &&
    a.asa[2] === b.asa[2] &&
    a.fw[0] === b.fw[0] &&
    a.fw[1] === b.fw[1] &&
    a.fw[2] === b.fw[2]
  );
}
