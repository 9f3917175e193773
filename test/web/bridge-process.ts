/** Runs the real bridge (`node bin/imu-bridge.js serve --replay …`) as a child process for browser tests. */
import { spawn, type ChildProcess } from 'node:child_process';
import { existsSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

/** The repository root. */
export const REPO = resolve(dirname(fileURLToPath(import.meta.url)), '..', '..');
const BIN = join(REPO, 'bin', 'imu-bridge.js');
const BUNDLED_DUMP = join(REPO, 'data', 'replay', 'broad-02-synth.dump');
const TRIAL = join(REPO, 'data', 'broad', '02_undisturbed_slow_rotation_B.csv.gz');

/** A running bridge. */
export interface BridgeProcess {
  child: ChildProcess;
  port: number;
  /** `http://127.0.0.1:PORT/` */
  url: string;
  /** Everything the process printed (stdout and stderr). */
  output: () => string;
  /** SIGTERM, waits for the exit, removes the recording folder. */
  stop(): Promise<void>;
}

/**
 * The replay dump for the tests: the bundled one when present, else one made from BROAD trial 02
 * with synthDump into a temporary folder.
 */
export async function replayDump(): Promise<string> {
  if (existsSync(BUNDLED_DUMP)) return BUNDLED_DUMP;
  const { readTrial } = await import('../../server/src/dataset/trial-reader.js');
  const { synthDump } = await import('../../server/src/dataset/synth-dump.js');
  const path = join(mkdtempSync(join(tmpdir(), 'imu-web-')), 'broad-02-synth.dump');
  writeFileSync(path, synthDump(readTrial(TRIAL)));
  return path;
}

/**
 * Starts `serve --replay dump` on `port` (0 = a free one) and resolves once it prints its URL.
 * @param extra more CLI arguments, e.g. `['--speed', '10', '--loop']`
 */
export async function startBridgeProcess(dump: string, port = 0, extra: string[] = []): Promise<BridgeProcess> {
  if (!existsSync(BIN)) throw new Error(`${BIN} is missing: the bridge CLI is needed for the browser tests`);
  const recordDir = mkdtempSync(join(tmpdir(), 'imu-web-rec-'));
  const child = spawn(process.execPath, [BIN, 'serve', '--replay', dump, '--http-port', String(port), '--record-dir', recordDir, ...extra], {
    cwd: REPO,
    stdio: ['ignore', 'pipe', 'pipe'],
  });
  let out = '';
  const exited = new Promise<void>((res) => child.once('exit', () => res()));
  const url = await new Promise<string>((res, rej) => {
    const timer = setTimeout(() => rej(new Error(`bridge did not start within 30 s:\n${out}`)), 30_000);
    const onData = (d: Buffer): void => {
      out += d.toString();
      const m = /open (http:\/\/[^\s]+)/.exec(out);
      if (m) {
        clearTimeout(timer);
        res(m[1].endsWith('/') ? m[1] : `${m[1]}/`);
      }
    };
    child.stdout?.on('data', onData);
    child.stderr?.on('data', onData);
    child.once('exit', (code) => {
      clearTimeout(timer);
      rej(new Error(`bridge exited (code ${code}) before serving:\n${out}`));
    });
  });
  return {
    child,
    port: Number(new URL(url).port),
    url,
    output: () => out,
    async stop() {
      if (child.exitCode === null && child.signalCode === null) child.kill('SIGTERM');
      await exited;
      rmSync(recordDir, { recursive: true, force: true });
    },
  };
}
