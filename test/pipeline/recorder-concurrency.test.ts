/** Two starts at once, and a stop or shutdown while a start is still opening its file. */
import { mkdtempSync, readdirSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { Recorder, checkRecordingName } from '../../server/src/pipeline/recorder.js';

const fdCount = (): number => readdirSync('/proc/self/fd').length;

describe('Recorder under concurrent commands', () => {
  it('two starts at once: one wins, the other gets IMU_ERR_RECORDING, no file or descriptor leaks', async () => {
    const dir = mkdtempSync(join(tmpdir(), 'imu-rec-conc-'));
    const rec = new Recorder(dir);
    const fds = fdCount();
    const results = await Promise.allSettled([rec.start('a.dump'), rec.start('b.dump')]);
    expect(results.map((r) => r.status)).toEqual(['fulfilled', 'rejected']);
    expect((results[1] as PromiseRejectedResult).reason).toMatchObject({ code: 'IMU_ERR_RECORDING', message: expect.stringContaining('already starting') });
    rec.write(Buffer.from([1, 2, 3]));
    const stopped = await rec.stop();
    expect(stopped.bytes).toBe(3);
    expect(readdirSync(dir)).toEqual(['a.dump']);
    expect(readFileSync(join(dir, 'a.dump'))).toEqual(Buffer.from([1, 2, 3]));
    expect(fdCount()).toBe(fds);
  });

  it('a stop or a shutdown right after a start waits for the file and closes it', async () => {
    const dir = mkdtempSync(join(tmpdir(), 'imu-rec-conc-'));
    const rec = new Recorder(dir);
    const fds = fdCount();
    const started = rec.start('c.dump');
    const stopped = rec.stop();
    await expect(started).resolves.toContain('c.dump');
    await expect(stopped).resolves.toMatchObject({ bytes: 0 });
    const again = rec.start('d.dump');
    const closed = rec.close();
    await again;
    await expect(closed).resolves.toMatchObject({ path: join(dir, 'd.dump') });
    expect(rec.state().active).toBe(false);
    expect(fdCount()).toBe(fds);
  });

  it('refuses names that start with - (they read as options to shell tools)', () => {
    expect(() => checkRecordingName('-rf.dump')).toThrow(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION' }));
    expect(() => checkRecordingName('ok-name.dump')).not.toThrow();
  });
});
