/** `serve --replay` checks its file at the door: a FIFO would block the read and the shutdown, a folder or an empty file replays nothing. */
import { execFileSync } from 'node:child_process';
import { mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { EXIT_RUNTIME, runCli } from '../../server/src/cli/main.js';
import { bufferIo } from './helpers.js';

describe('serve --replay FILE', () => {
  const dir = mkdtempSync(join(tmpdir(), 'imu-replay-door-'));
  const fifo = join(dir, 'pipe');
  execFileSync('mkfifo', [fifo]);
  const empty = join(dir, 'empty.dump');
  writeFileSync(empty, '');

  for (const [what, path, message] of [
    ['a FIFO', fifo, /not a regular file/],
    ['a folder', dir, /is a folder/],
    ['an empty file', empty, /is empty/],
    ['a missing file', join(dir, 'nope.dump'), /not found/],
  ] as const) {
    it(`refuses ${what} with IMU_ERR_FILE before serving anything`, async () => {
      const io = bufferIo();
      expect(await runCli(['serve', '--replay', path, '--http-port', '0'], io)).toBe(EXIT_RUNTIME);
      expect(io.stderr).toMatch(/IMU_ERR_FILE/);
      expect(io.stderr).toMatch(message);
      expect(io.stdout).not.toContain('open http');
    });
  }
});
