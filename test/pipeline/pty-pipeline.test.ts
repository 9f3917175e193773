import { describe, it, expect } from 'vitest';
import { mkdtempSync, readFileSync, promises as fsp } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { openPtyPair } from '../helpers/pty.js';
import { SerialSource } from '../../server/src/sources/serial-source.js';
import { Pipeline, type MessageSink } from '../../server/src/pipeline/pipeline.js';
import { readTrial } from '../../server/src/dataset/trial-reader.js';
import { synthDump } from '../../server/src/dataset/synth-dump.js';

class Sink implements MessageSink {
  seqs: number[] = [];
  clientCount = 1;
  droppedMessages = 0;
  broadcastDroppable(m: { type?: string; seq?: number }): void {
    if (m.type === 'orientation') this.seqs.push(m.seq!);
  }
  broadcast(): void {}
}

describe('serial pty → pipeline → recorder', () => {
  it('decodes every frame written into a pty and records the bytes exactly', async () => {
    const pair = await openPtyPair();
    const dump = synthDump(readTrial('data/broad/02_undisturbed_slow_rotation_B.csv.gz')).subarray(0, 60_000);
    const src = new SerialSource({ path: pair.a, silenceTimeoutMs: 0 });
    const p = new Pipeline(src, { recordDir: mkdtempSync(join(tmpdir(), 'imu-pty-')) });
    const sink = new Sink();
    const opened = new Promise<void>((res) => src.on('status', (s: { state: string }) => s.state === 'open' && res()));
    p.start(sink);
    await opened;
    const path = await p.recorder.start('pty.dump');
    // Async writes: a blocking write into a full pty would stall the reader in this same process.
    const fh = await fsp.open(pair.b, 'w');
    for (let i = 0; i < dump.length; i += 600) await fh.write(dump, i, Math.min(600, dump.length - i));
    const t0 = Date.now();
    while (p.status().counters.bytes < dump.length && Date.now() - t0 < 5000) await new Promise((r) => setTimeout(r, 10));
    await fh.close();
    const { bytes } = await p.recorder.stop();
    await p.stop();
    expect(bytes).toBe(dump.length);
    expect(readFileSync(path).equals(dump)).toBe(true);
    const st = p.status().counters;
    expect(st.crcErrors + st.resyncs + st.badFrames + st.lost).toBe(0);
    expect(sink.seqs.length).toBe(st.samples);
    for (let i = 1; i < sink.seqs.length; i++) expect(sink.seqs[i]).toBe(sink.seqs[i - 1] + 1);
  });
});
