// `npm test`'s static checks (type-check of the server and tests, of the page, and ESLint) run side
// by side: each is single-threaded, so on two cores this takes the longest one's time, not the sum.
// Each one's output is printed whole when it ends; the exit code is non-zero if any failed.
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import { dirname, join } from 'node:path';

const require = createRequire(import.meta.url);
/** The script a package names as its command `name` (its package.json's `bin`). */
function bin(pkg, name) {
  const manifest = require.resolve(`${pkg}/package.json`);
  const entry = require(manifest).bin;
  return join(dirname(manifest), typeof entry === 'string' ? entry : entry[name]);
}
const CHECKS = [
  ['tsc --noEmit -p .', bin('typescript', 'tsc'), ['--noEmit', '-p', '.']],
  ['tsc -p web', bin('typescript', 'tsc'), ['-p', 'web']],
  ['eslint .', bin('eslint', 'eslint'), ['.']],
];

const results = await Promise.all(
  CHECKS.map(
    ([name, bin, args]) =>
      new Promise((done) => {
        const started = Date.now();
        const child = spawn(process.execPath, [bin, ...args], { stdio: ['ignore', 'pipe', 'pipe'] });
        let out = '';
        child.stdout.on('data', (d) => (out += d));
        child.stderr.on('data', (d) => (out += d));
        child.on('error', (err) => {
          process.stdout.write(`FAIL ${name} (${err.message})\n${out}`);
          done({ name, ok: false });
        });
        child.on('close', (code, signal) => {
          const s = (Date.now() - started) / 1000;
          const ok = code === 0;
          process.stdout.write(`${ok ? 'ok  ' : 'FAIL'} ${name} (${s.toFixed(1)} s${ok ? '' : `, ${signal ?? `exit ${code}`}`})\n${out}`);
          done({ name, ok });
        });
      }),
  ),
);
process.exitCode = results.every((r) => r.ok) ? 0 : 1;
