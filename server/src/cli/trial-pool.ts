/**
 * `eval` on several cores: trials are independent, so this thread and worker threads (one thread
 * per core by default, this one included) each take the next trial from one shared counter until
 * none is left, the largest file first so that no core is left with a long trial at the end, and
 * read it themselves (gunzip and parse run in parallel); the results come back in the order of the
 * paths. This thread scores too rather than wait: a worker's start (its own Node and module load,
 * a few hundred ms of CPU here) is paid once less, and this thread starts scoring while the workers
 * start. Worker threads need the compiled worker (dist/cli/trial-worker.js); run from the
 * TypeScript sources (tests, tsx), there is none and every trial is scored in this thread, with
 * the same results.
 */
import { existsSync, statSync } from 'node:fs';
import { availableParallelism } from 'node:os';
import { fileURLToPath } from 'node:url';
import { Worker } from 'node:worker_threads';
import { ImuError, type ImuErrorCode } from '../errors.js';
import { meanScore, type ErrorScore } from '../dataset/broad-metric.js';
import { readTrial } from '../dataset/trial-reader.js';
import type { EvalOptions, TrialResult } from './trial-evaluation.js';

/** What each worker is started with. */
export interface TrialWorkerData {
  options: EvalOptions;
  /** The trial files, in the order given. */
  paths: string[];
  /** Indices into `paths` in the order the trials are taken. */
  order: number[];
  /** One Int32 over shared memory: the next position in `order` to take (Atomics.add). */
  next: SharedArrayBuffer;
}

/** A worker's answer for one trial (`index` into the paths). */
export type TrialJobReply = { index: number; result: TrialResult } | { index: number; error: { message: string; code?: string; details?: unknown } };

const WORKER_URL = new URL('./trial-worker.js', import.meta.url);

/** Threads `evaluateTrialsParallel` would score on for `trials` trials with `jobs` asked (0: one per core), this one included. */
function threadCount(trials: number, jobs = 0): number {
  if (!existsSync(fileURLToPath(WORKER_URL))) return 1;
  return Math.max(1, Math.min(trials, jobs > 0 ? jobs : availableParallelism()));
}

/** Indices of `paths` by file size, largest first (a trial's work grows with its size); unreadable ones last, for the reader to report. */
function largestFirst(paths: string[]): number[] {
  const size = paths.map((p) => {
    try {
      return statSync(p).size;
    } catch {
      return -1;
    }
  });
  return paths.map((_, i) => i).sort((a, b) => size[b] - size[a] || a - b);
}

/** The error a worker reported, as thrown in it (an ImuError keeps its code). */
function workerError(e: { message: string; code?: string; details?: unknown }): Error {
  return e.code?.startsWith('IMU_ERR_') ? new ImuError(e.code as ImuErrorCode, e.message, e.details as Record<string, unknown> | undefined) : new Error(e.message);
}

/** `evaluateTrials` (trial-evaluation.ts) on `jobs` threads (0: one per core; this one and `jobs` − 1 workers); same results, in the order of `paths`; `onProgress(done)` per trial. */
export async function evaluateTrialsParallel(paths: string[], o: EvalOptions, jobs = 0, onProgress?: (done: number) => void): Promise<{ trials: TrialResult[]; mean: ErrorScore }> {
  const n = threadCount(paths.length, jobs);
  if (n <= 1) return (await import('./trial-evaluation.js')).evaluateTrials(paths, o, onProgress);
  const results: TrialResult[] = new Array(paths.length);
  const data: TrialWorkerData = { options: o, paths, order: largestFirst(paths), next: new SharedArrayBuffer(4) };
  const next = new Int32Array(data.next);
  let done = 0;
  let failed: Error | null = null;
  const workers: Worker[] = [];
  try {
    await new Promise<void>((resolve, reject) => {
      const fail = (err: Error): void => {
        failed ??= err;
        // No more trials taken: the workers end after the one they are scoring.
        Atomics.store(next, 0, data.order.length);
        reject(err);
      };
      const finished = (index: number, result: TrialResult): void => {
        results[index] = result;
        onProgress?.(++done);
        if (done === paths.length) resolve();
      };
      for (let i = 1; i < n; i++) {
        const w = new Worker(WORKER_URL, { workerData: data });
        workers.push(w);
        w.on('message', (r: TrialJobReply) => ('error' in r ? fail(workerError(r.error)) : finished(r.index, r.result)));
        w.on('error', fail);
        // A worker ends (code 0) when no trial is left for it, its messages delivered before 'exit'.
        w.on('exit', (code) => {
          if (code !== 0) fail(new Error(`eval worker exited (code ${code}) before the trials were scored`));
        });
      }
      // Loaded while the workers start.
      void (async () => {
        const { evaluateTrial } = await import('./trial-evaluation.js');
        for (let k = Atomics.add(next, 0, 1); k < data.order.length && failed === null; k = Atomics.add(next, 0, 1)) {
          const index = data.order[k];
          finished(index, evaluateTrial(readTrial(paths[index]), o));
          // Between trials, the workers' results (and the progress bar) are taken in.
          await new Promise<void>((r) => setImmediate(r));
        }
      })().catch((err: Error) => fail(err));
    });
  } finally {
    await Promise.all(workers.map((w) => w.terminate()));
  }
  return { trials: results, mean: meanScore(results.map((t) => t.score)) };
}
