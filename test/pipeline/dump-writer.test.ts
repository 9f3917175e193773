import { describe, it, expect } from 'vitest';
import { mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { randomBytes } from 'node:crypto';
import { DumpWriter } from '../../server/src/pipeline/dump-writer.js';

const dir = mkdtempSync(join(tmpdir(), 'imu-dw-'));

describe('DumpWriter', () => {
  it('loses no byte under load, even when the caller reuses its buffer', async () => {
    const path = join(dir, 'load.dump');
    const w = await DumpWriter.open(path);
    const src = randomBytes(8 * 1024 * 1024);
    const scratch = Buffer.alloc(4096);
    let off = 0;
    let i = 0;
    while (off < src.length) {
      const n = Math.min(src.length - off, 1 + ((i++ * 7919) % 4096));
      src.copy(scratch, 0, off, off + n);
      expect(w.write(scratch.subarray(0, n))).toBe(true);
      scratch.fill(0xee);
      off += n;
      if (i % 500 === 0) await new Promise((r) => setImmediate(r));
    }
    expect(await w.close()).toBe(src.length);
    expect(readFileSync(path).equals(src)).toBe(true);
  });

  it('refuses to overwrite and reports IMU_ERR_RECORDING', async () => {
    const path = join(dir, 'exists.dump');
    writeFileSync(path, 'x');
    await expect(DumpWriter.open(path)).rejects.toMatchObject({ code: 'IMU_ERR_RECORDING', details: { errno: 'EEXIST' } });
    await expect(DumpWriter.open(join(path, 'sub.dump'))).rejects.toMatchObject({ code: 'IMU_ERR_RECORDING' });
  });

  it('names the errno once in the message', async () => {
    const path = join(dir, 'twice.dump');
    writeFileSync(path, 'x');
    const err = (await DumpWriter.open(path).then(
      () => new Error('opened'),
      (e: Error) => e,
    ));
    expect(err.message).toMatch(/^recording .*twice\.dump: EEXIST: file already exists/);
    expect(err.message.match(/EEXIST/g)).toHaveLength(1);
  });

  it('a full disk becomes one error event, later writes are refused', async () => {
    const w = await DumpWriter.open('/dev/full', { exclusive: false });
    const errors: Array<{ code: string }> = [];
    w.on('error', (e) => errors.push(e));
    w.write(Buffer.alloc(1000));
    await new Promise((r) => setTimeout(r, 20));
    expect(errors).toHaveLength(1);
    expect(errors[0].code).toBe('IMU_ERR_RECORDING');
    expect(w.write(Buffer.alloc(10))).toBe(false);
    await w.close();
  });

  it('an overfull queue fails loudly instead of dropping bytes', async () => {
    const w = await DumpWriter.open(join(dir, 'q.dump'), { maxQueueBytes: 1000 });
    const errors: unknown[] = [];
    w.on('error', (e) => errors.push(e));
    expect(w.write(Buffer.alloc(800))).toBe(true);
    expect(w.write(Buffer.alloc(800))).toBe(false);
    expect(errors).toHaveLength(1);
    await w.close();
  });
});
