/**
 * Tells from the first bytes on a port whether it speaks our binary protocol or the course
 * firmware's text stream, then routes all bytes (those probed included) to the right parser.
 *
 * `StreamDemux` (an EventEmitter; feed it with `push(chunk)`) emits:
 * - `'kind'` (`'binary' | 'text'`) once the stream is recognised, and again if it changes;
 * - `'frame'` (DeviceFrame) for each binary frame (with `reuseSampleFrames`, every sample frame is
 *   one reused object, valid only during the event; with `onFrame`, frames go there instead), `'text'` (TextRecord) for each text record;
 * - `'line'` (string, trimmed) for each non-blank text line, understood or not (for relaying);
 * - `'warning'` (a DecoderWarning of frame-decoder.ts) for dropped binary frames.
 * Rules: one valid CRC-checked frame means binary (text lines contain no 0x00, so they can never
 * form one); two recognised text records and no 0x00 byte mean text. Until then at most
 * PROBE_BYTES are held (the oldest are dropped). After a decision, PROBE_BYTES without any valid
 * output from the chosen parser send the demux back to probing (e.g. the board was reflashed).
 */
import { EventEmitter } from 'node:events';
import { FrameDecoderCore, type DecoderCounters } from './frame-decoder.js';
import { reusingDevicePayloadParser, type DeviceFrame } from './frames.js';
import { TextLineParserCore, type TextParserCounters, type TextRecord } from './text-stream-parser.js';

/** What a port speaks. */
export type StreamKind = 'binary' | 'text';

/** Bytes held while probing and the silence that restarts probing, bytes. */
export const PROBE_BYTES = 4096;
/** Recognised text records needed to decide for text. */
const TEXT_RECORDS_NEEDED = 2;

/** Options of {@link StreamDemux}. */
interface StreamDemuxOptions {
  /** Decode every sample frame into one reused object (no allocation per sample; a listener must not keep it). Default false. */
  reuseSampleFrames?: boolean;
  /** Where each binary frame goes instead of the `'frame'` event: one call per frame rather than an emit, on the sample path. */
  onFrame?: (f: DeviceFrame) => void;
}

/** Demultiplexer of binary frames and course text records; see the file header. */
export class StreamDemux extends EventEmitter {
  private current: StreamKind | null = null;
  private lastEmitted: StreamKind | null = null;
  private held: Buffer[] = [];
  private heldBytes = 0;
  private sawZero = false;
  private probeBinary = new FrameDecoderCore();
  private probeText = new TextLineParserCore();
  private probeTextRecords = 0;
  private binary: FrameDecoderCore;
  private text = new TextLineParserCore();
  private bytesSinceOutput = 0;
  /** `options.onFrame`, or the `'frame'` event. */
  private readonly onFrame: (f: DeviceFrame) => void;
  private readonly onText = (r: TextRecord): void => void this.emit('text', r);

  constructor(options: StreamDemuxOptions = {}) {
    super();
    this.onFrame = options.onFrame ?? ((f) => void this.emit('frame', f));
    const parse = options.reuseSampleFrames === true ? reusingDevicePayloadParser() : undefined;
    this.binary = new FrameDecoderCore({ parse, onWarning: (w) => this.emit('warning', w) });
    this.text.onLine = (line) => this.emit('line', line);
  }

  /** The recognised stream, or null while probing. */
  get kind(): StreamKind | null {
    return this.current;
  }

  /** Counters of the binary decoder (all bytes routed to it since start). */
  get binaryCounters(): DecoderCounters {
    return this.binary.counters;
  }

  /** Counters of the text parser. */
  get textCounters(): TextParserCounters {
    return this.text.counters;
  }

  /** Feeds bytes from the port. */
  push(chunk: Uint8Array): void {
    if (this.current === null) this.probe(chunk);
    else this.route(chunk);
  }

  private probe(chunk: Uint8Array): void {
    const copy = Buffer.from(chunk); // the caller may reuse its buffer
    this.held.push(copy);
    this.heldBytes += copy.length;
    while (this.heldBytes - this.held[0].length >= PROBE_BYTES) this.heldBytes -= this.held.shift()!.length;
    if (copy.includes(0)) this.sawZero = true;
    let frames = 0;
    this.probeBinary.push(copy, () => frames++);
    this.probeText.push(copy, () => this.probeTextRecords++);
    let kind: StreamKind | null = null;
    if (frames > 0) kind = 'binary';
    else if (!this.sawZero && this.probeTextRecords >= TEXT_RECORDS_NEEDED) kind = 'text';
    if (kind === null) return;
    const held = Buffer.concat(this.held);
    this.resetProbe();
    this.current = kind;
    this.bytesSinceOutput = 0;
    if (kind === 'binary') this.binary.discardPartial();
    if (kind !== this.lastEmitted) this.emit('kind', kind);
    this.lastEmitted = kind;
    this.route(held);
  }

  private route(chunk: Uint8Array): void {
    // Output is counted from the parsers' counters: no closure per chunk.
    let out: number;
    if (this.current === 'binary') {
      const before = this.binary.counters.frames;
      this.binary.push(chunk, this.onFrame);
      out = this.binary.counters.frames - before;
    } else {
      const before = this.text.counters.records;
      this.text.push(chunk, this.onText);
      out = this.text.counters.records - before;
    }
    this.bytesSinceOutput = out > 0 ? 0 : this.bytesSinceOutput + chunk.length;
    if (this.bytesSinceOutput >= PROBE_BYTES) {
      this.current = null;
      this.bytesSinceOutput = 0;
    }
  }

  private resetProbe(): void {
    this.held = [];
    this.heldBytes = 0;
    this.sawZero = false;
    this.probeBinary = new FrameDecoderCore();
    this.probeText = new TextLineParserCore();
    this.probeTextRecords = 0;
  }
}
