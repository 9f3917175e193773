/** makeDirectory: `mkdir -p` that fails at once where Node's recursive mkdir spins (under /proc). */
import { existsSync, mkdtempSync, statSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { makeDirectory } from '../server/src/make-dir.js';

describe('makeDirectory', () => {
  it('makes missing parents and accepts a folder that exists', () => {
    const root = mkdtempSync(join(tmpdir(), 'imu-mkdir-'));
    const deep = join(root, 'a', 'b', 'c');
    makeDirectory(deep);
    expect(statSync(deep).isDirectory()).toBe(true);
    makeDirectory(deep);
    makeDirectory(root);
  });

  it('refuses a path through a file with ENOTDIR', () => {
    const root = mkdtempSync(join(tmpdir(), 'imu-mkdir-'));
    writeFileSync(join(root, 'file'), 'x');
    expect(() => makeDirectory(join(root, 'file', 'sub'))).toThrow(expect.objectContaining({ code: 'ENOTDIR' }));
    expect(() => makeDirectory(join(root, 'file'))).toThrow(expect.objectContaining({ code: 'ENOTDIR' }));
  });

  it('fails at once under /proc, where mkdirSync(…, { recursive: true }) never returns', () => {
    expect(() => makeDirectory('/proc/imu-bridge-test/recordings')).toThrow(expect.objectContaining({ code: 'ENOENT' }));
    expect(existsSync('/proc/imu-bridge-test')).toBe(false);
  });
});
