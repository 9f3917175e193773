/**
 * Source bytes → SI samples for one device stream: binary/text detection, frame decoding, unit
 * conversion with the latest info frame, device log frames, device resets (seq restart: the clock
 * starts over), replay loops (a quiet restart); course text records are handed on as they are.
 */
import type { ImuErrorCode } from '../errors.js';
import type { ImuSample } from '../sample.js';
import { emptyCounters, type DecoderCounters, type DecoderWarning } from '../protocol/frame-decoder.js';
import { StreamDemux, type StreamKind } from '../protocol/stream-detector.js';
import type { TextRecord } from '../protocol/text-stream-parser.js';
import { LOG_ERROR, LOG_WARNING, type DeviceFrame, type InfoFrame } from '../protocol/frames.js';
import { UnitConverter, type ConverterWarning } from '../protocol/unit-converter.js';
import type { LogLevel } from '../server/ws-hub.js';

/** Callbacks of a {@link DeviceSession}. */
export interface DeviceSessionHandlers {
  /** A converted sample; the object is reused, valid only during the call. */
  sample(s: ImuSample): void;
  /** Every info frame; `changed` when its configuration differs from the previous one. */
  info(info: InfoFrame, changed: boolean): void;
  /** Device log frames and decode problems (already throttled by the caller if needed). */
  log(level: LogLevel, message: string, code?: ImuErrorCode): void;
  /** The device was reset (seq went backwards). */
  reset(): void;
  /** A course text-stream record. */
  text(r: TextRecord): void;
  /** The stream was recognised (or changed kind). */
  kind(k: StreamKind): void;
}

/** Decoder counters plus conversion drops. */
export interface SessionCounters extends DecoderCounters {
  /** Samples the converter could not convert (no info yet, bad values). */
  unconverted: number;
  /** Text stream: records parsed, lines not understood. */
  text_records: number;
  text_bad_lines: number;
  /** Device clock steps the converter replaced by the nominal period. */
  time_jumps: number;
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
  private readonly out: ImuSample = { seq: 0, tUs: 0, t: 0, dt: 0, gyr: [0, 0, 0], acc: [0, 0, 0], mag: null, flags: 0 };
  private readonly onFrame = (f: DeviceFrame): void => this.frame(f);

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
      unconverted: c.no_info + c.bad_values,
      time_jumps: c.time_jumps,
      text_records: this.pastText.records + t.records,
      text_bad_lines: this.pastText.badLines + t.unknown + t.malformed + t.too_long,
    };
  }

  private newDemux(): StreamDemux {
    const d = new StreamDemux();
    d.on('frame', this.onFrame);
    d.on('warning', (w: DecoderWarning) => this.decoderWarning(w));
    d.on('text', (r: TextRecord) => this.h.text(r));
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
        if (this.converter.convertInto(f, this.out)) this.h.sample(this.out);
        return;
      case 'info': {
        const prev = this.converter.info;
        if (this.converter.setInfo(f)) this.h.info(f, prev === null || !sameConfig(prev, f));
        return;
      }
      case 'log':
        this.h.log(LEVELS[f.level] ?? 'info', `device: ${f.text}`);
        return;
      case 'ack':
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
    this.h.log('warn', w.message, w.code);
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
