import { describe, it, expect } from 'vitest';
import { mkdtempSync, readFileSync, writeFileSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { Recorder, checkRecordingName, defaultRecordingName } from '../../server/src/pipeline/recorder.js';

describe('Recorder', () => {
  it('records into its folder and reports state changes', async () => {
    const dir = join(mkdtempSync(join(tmpdir(), 'imu-rec-')), 'recordings');
    const r = new Recorder(dir);
    const changes: unknown[] = [];
    r.on('change', (s) => changes.push(s));
    const path = await r.start('a.dump');
    expect(path).toBe(join(dir, 'a.dump'));
    r.write(Buffer.from([1, 2, 3]));
    r.write(Buffer.from([0, 4]));
    expect(r.state()).toEqual({ active: true, path, bytes: 5 });
    await expect(r.start('b.dump')).rejects.toMatchObject({ code: 'IMU_ERR_RECORDING' });
    expect(await r.stop()).toEqual({ path, bytes: 5 });
    expect([...readFileSync(path)]).toEqual([1, 2, 3, 0, 4]);
    expect(r.state()).toEqual({ active: false, path, bytes: 5 });
    expect(changes).toHaveLength(2);
    await expect(r.stop()).rejects.toMatchObject({ code: 'IMU_ERR_RECORDING' });
  });

  it('refuses names that are not plain file names', async () => {
    const r = new Recorder(mkdtempSync(join(tmpdir(), 'imu-rec-')));
    for (const n of ['../x', '..', '.hidden', 'a/b', '', 'x'.repeat(65), 'a\0b']) {
      await expect(r.start(n)).rejects.toMatchObject({ code: 'IMU_ERR_BAD_OPTION' });
    }
    expect(() => checkRecordingName(defaultRecordingName())).not.toThrow();
  });

  it('an unwritable folder becomes an error state, not a crash', async () => {
    const base = mkdtempSync(join(tmpdir(), 'imu-rec-'));
    writeFileSync(join(base, 'file'), '');
    const r = new Recorder(join(base, 'file'));
    await expect(r.start('a.dump')).rejects.toMatchObject({ code: 'IMU_ERR_RECORDING' });
    expect(r.state()).toMatchObject({ active: false, error: { code: 'IMU_ERR_RECORDING' } });
    r.write(Buffer.from([1]));
    expect(existsSync(join(base, 'file', 'a.dump'))).toBe(false);
  });
});
