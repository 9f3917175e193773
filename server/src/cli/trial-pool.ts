/**
 * `eval` on several cores: trials are independent, so each worker thread (one per core by
 * default) takes the next trial from one shared counter until none is left, the largest file
 * first so that no core is left with a long trial at the end, and reads it itself (gunzip and
 * parse run in parallel, not in this thread before the scoring can start); the results come back
 * in the order of the paths. Worker threads need the compiled worker (dist/cli/trial-worker.js);
 * run from the TypeScript sources (tests, tsx), there is none and the trials are scored in this
 * thread, with the same results. This thread loads the scoring code only then.
 */
import { existsSync, statSync } from 'node:fs';
import { availableParallelism } from 'node:os';
import { fileURLToPath } from 'node:url';
import { Worker } from 'node:worker_threads';
import { ImuError, type ImuErrorCode } from '../errors.js';
import { meanScore, type ErrorScore } from '../dataset/broad-metric.js';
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

/** Worker threads `evaluateTrialsParallel` would use for `trials` trials with `jobs` asked (0: one per core); 1 means in this thread. */
function workerCount(trials: number, jobs = 0): number {
  if (!existsSync(fileURLToPath(WORKER_URL))) return 1;
  return Math.max(1, Math.min(trials, jobs > 0 ? jobs : availableParallelism()));
}

/** Indices of `paths` by file size, largest first (a trial's work grows with its size); unreadable ones last, for the worker to report. */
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

/** `evaluateTrials` (trial-evaluation.ts) on `jobs` worker threads (0: one per core); same results, in the order of `paths`; `onProgress(done)` per trial. */
export async function evaluateTrialsParallel(paths: string[], o: EvalOptions, jobs = 0, onProgress?: (done: number) => void): Promise<{ trials: TrialResult[]; mean: ErrorScore }> {
  const n = workerCount(paths.length, jobs);
  if (n <= 1) return (await import('./trial-evaluation.js')).evaluateTrials(paths, o, onProgress);
  const results: TrialResult[] = new Array(paths.length);
  const data: TrialWorkerData = { options: o, paths, order: largestFirst(paths), next: new SharedArrayBuffer(4) };
  let done = 0;
  let exited = 0;
  const workers: Worker[] = [];
  try {
    await new Promise<void>((resolve, reject) => {
      for (let i = 0; i < n; i++) {
        const w = new Worker(WORKER_URL, { workerData: data });
        workers.push(w);
        w.on('message', (r: TrialJobReply) => {
          if ('error' in r) {
            const e = r.error;
            reject(e.code?.startsWith('IMU_ERR_') ? new ImuError(e.code as ImuErrorCode, e.message, e.details as Record<string, unknown> | undefined) : new Error(e.message));
            return;
          }
          results[r.index] = r.result;
          onProgress?.(++done);
          if (done === paths.length) resolve();
        });
        w.on('error', reject);
        // A worker ends when no trial is left for it (its messages are delivered before 'exit').
        w.on('exit', (code) => {
          exited++;
          if (code !== 0 || (exited === n && done < paths.length)) reject(new Error(`eval worker exited (code ${code}) before the trials were scored`));
        });
      }
    });
  } finally {
    await Promise.all(workers.map((w) => w.terminate()));
  }
  return { trials: results, mean: meanScore(results.map((t) => t.score)) };
}
