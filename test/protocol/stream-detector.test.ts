import { describe, it, expect } from 'vitest';
import { readFileSync } from 'node:fs';
import { StreamDemux, PROBE_BYTES, type StreamKind } from '../../server/src/protocol/stream-detector.js';
import { FrameDecoderCore } from '../../server/src/protocol/frame-decoder.js';
import type { DeviceFrame } from '../../server/src/protocol/frames.js';
import type { TextRecord } from '../../server/src/protocol/text-stream-parser.js';

const DUMP = readFileSync(new URL('../fixtures/broad07-fast-rotation-10s.dump', import.meta.url));
const TEXT = Buffer.from(
  Array.from({ length: 200 }, (_, i) => `QG 1.000 0.000 0.000 0.000\nEA ${i}.000 0.000 0.000\nQC 0.999 0.010 0.000 0.000\n`).join(''),
  'ascii',
);

function run(chunks: Uint8Array[]): { kinds: StreamKind[]; frames: DeviceFrame[]; texts: TextRecord[]; demux: StreamDemux } {
  const demux = new StreamDemux();
  const kinds: StreamKind[] = [];
  const frames: DeviceFrame[] = [];
  const texts: TextRecord[] = [];
  demux.on('kind', (k: StreamKind) => kinds.push(k));
  demux.on('frame', (f: DeviceFrame) => frames.push(f));
  demux.on('text', (r: TextRecord) => texts.push(r));
  for (const c of chunks) demux.push(c);
  return { kinds, frames, texts, demux };
}

const chunked = (b: Buffer, n: number): Buffer[] => Array.from({ length: Math.ceil(b.length / n) }, (_, i) => b.subarray(i * n, (i + 1) * n));

describe('StreamDemux', () => {
  it('recognises the binary protocol and loses no frame, in any chunking', () => {
    for (const [n, bytes] of [[1, 6000], [5, DUMP.length], [64, DUMP.length], [100_000, DUMP.length]]) {
      const dump = DUMP.subarray(0, bytes);
      const all: DeviceFrame[] = [];
      new FrameDecoderCore().push(dump, (f) => all.push(f));
      const { kinds, frames, texts, demux } = run(chunked(dump, n));
      expect(kinds).toEqual(['binary']);
      expect(frames).toEqual(all);
      expect(texts).toEqual([]);
      expect(demux.kind).toBe('binary');
    }
  });

  it('hands frames to onFrame instead of the frame event, the same frames, and still re-probes on silence', () => {
    const all: DeviceFrame[] = [];
    new FrameDecoderCore().push(DUMP, (f) => all.push(f));
    const direct: DeviceFrame[] = [];
    const demux = new StreamDemux({ onFrame: (f) => direct.push(f) });
    let emitted = 0;
    demux.on('frame', () => emitted++);
    for (const c of chunked(DUMP, 64)) demux.push(c);
    expect(direct).toEqual(all);
    expect(emitted).toBe(0);
    // Frames count as output: PROBE_BYTES of text (no frame) after them send the demux back to probing.
    expect(demux.kind).toBe('binary');
    demux.push(TEXT.subarray(0, PROBE_BYTES));
    expect(demux.kind).toBe(null);
  });

  it('recognises the course text stream and loses no line', () => {
    for (const n of [1, 13, 100_000]) {
      const { kinds, frames, texts } = run(chunked(TEXT, n));
      expect(kinds).toEqual(['text']);
      expect(frames).toEqual([]);
      expect(texts).toHaveLength(600);
    }
  });

  it("emits each text line, the probed ones included, as 'line' for relaying", () => {
    const demux = new StreamDemux();
    const lines: string[] = [];
    demux.on('line', (l: string) => lines.push(l));
    for (const c of chunked(Buffer.concat([TEXT, Buffer.from('WARNING: I2C problem\r\n')]), 7)) demux.push(c);
    expect(lines).toHaveLength(601);
    expect(lines[0]).toBe('QG 1.000 0.000 0.000 0.000');
    expect(lines[600]).toBe('WARNING: I2C problem');
  });

  it('starts mid-stream: garbage or a half frame before binary still gives binary', () => {
    const { kinds, frames } = run([Buffer.from('\xff\x13garbage', 'latin1'), DUMP.subarray(17)]);
    expect(kinds).toEqual(['binary']);
    expect(frames.length).toBeGreaterThan(2800);
  });

  it('stays undecided on noise without holding more than PROBE_BYTES', () => {
    const noise = Buffer.alloc(3 * PROBE_BYTES, 0x41);
    const { kinds, demux } = run(chunked(noise, 100));
    expect(kinds).toEqual([]);
    expect(demux.kind).toBeNull();
  });

  it('re-probes after the stream changes (text board reflashed with our firmware)', () => {
    const silence = Buffer.alloc(PROBE_BYTES, 0x20); // neither frames nor records
    const { kinds, frames, texts } = run([...chunked(TEXT, 500), silence, ...chunked(DUMP, 500)]);
    expect(kinds).toEqual(['text', 'binary']);
    expect(texts).toHaveLength(600);
    expect(frames.length).toBeGreaterThan(2800);
  });
});
