/** A socat pty pair for benchmark and soak scripts (outside vitest; tests use test/helpers/pty.ts). */
import { spawn, type ChildProcess } from 'node:child_process';
import { existsSync, unlinkSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

/** Two linked ptys: the bridge opens `a`, the script writes device bytes into `b`. */
export interface SocatPair {
  a: string;
  b: string;
  /** Kills socat (unplug); resolves when the links are gone. */
  kill(): Promise<void>;
  /** Starts socat again on the same links (replug). */
  restart(): Promise<void>;
}

function start(a: string, b: string): Promise<ChildProcess> {
  for (const p of [a, b]) if (existsSync(p)) unlinkSync(p);
  const child = spawn('socat', [`pty,raw,echo=0,link=${a}`, `pty,raw,echo=0,link=${b}`], { stdio: 'ignore' });
  return new Promise((res, rej) => {
    const t0 = Date.now();
    const poll = setInterval(() => {
      if (existsSync(a) && existsSync(b)) {
        clearInterval(poll);
        res(child);
      } else if (Date.now() - t0 > 5000) {
        clearInterval(poll);
        child.kill('SIGKILL');
        rej(new Error('socat did not start'));
      }
    }, 5);
    child.once('error', (e) => {
      clearInterval(poll);
      rej(e);
    });
  });
}

/** Opens a pair; `process.on('exit')` kills it as a last resort. */
export async function openSocatPair(tag: string): Promise<SocatPair> {
  const base = join(tmpdir(), `imu-${tag}-${process.pid}`);
  const a = `${base}-A`;
  const b = `${base}-B`;
  let child: ChildProcess | null = await start(a, b);
  process.once('exit', () => child?.kill('SIGKILL'));
  const kill = async (): Promise<void> => {
    const c = child;
    child = null;
    if (c === null || c.exitCode !== null) return;
    await new Promise<void>((res) => {
      c.once('exit', () => res());
      c.kill('SIGTERM');
    });
    for (const p of [a, b]) if (existsSync(p)) unlinkSync(p);
  };
  return {
    a,
    b,
    kill,
    restart: async () => {
      await kill();
      child = await start(a, b);
    },
  };
}
