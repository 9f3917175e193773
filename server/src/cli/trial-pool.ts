/**
 * `eval` on several cores, as a two-stage pipeline: reader threads read, gunzip and parse each
 * trial and synthesise the device's dump for it (prepareTrial); scorer threads decode that as a
 * live board's bytes, run the filter and score (evaluatePrepared). Half the threads
 * read, half score (this thread is a scorer): the two halves cost about the same, and each thread
 * compiles only its own half's code. Split by trials instead, every thread warmed up the whole path on its
 * first trial and compiled all of it again; on two cores that made two threads only 1.2× as fast as
 * one. Readers take trials from one shared counter, the largest file first; at most two prepared
 * trials per scorer wait or are being scored (a shared count the readers wait on), so memory stays
 * bounded however many trials are given. The results come back in the order of the paths. Worker
 * threads need the compiled worker (dist/cli/trial-worker.js); run from the TypeScript sources
 * (tests, tsx), there is none and every trial is scored in this thread, with the same results.
 */
import { existsSync, statSync } from 'node:fs';
import { availableParallelism } from 'node:os';
import { fileURLToPath } from 'node:url';
import { Worker } from 'node:worker_threads';
import { ImuError, type ImuErrorCode } from '../errors.js';
import { meanScore, type ErrorScore } from '../dataset/broad-metric.js';
import type { EvalOptions, PreparedTrial, TrialResult } from './trial-evaluation.js';

/** Slots of the shared control array (Int32 each). */
export const POOL_NEXT = 0;
/** Prepared trials posted and not yet scored. */
export const POOL_IN_FLIGHT = 1;
const POOL_SLOTS = 2;

/** What each worker is started with. */
export interface TrialWorkerData {
  /** 'reader': prepares trials and posts them; 'scorer': scores the prepared trials it is sent. */
  role: 'reader' | 'scorer';
  options: EvalOptions;
  /** The trial files, in the order given. */
  paths: string[];
  /** Indices into `paths` in the order the trials are taken. */
  order: number[];
  /** Int32 slots over shared memory: POOL_NEXT (the next position in `order`, Atomics.add) and POOL_IN_FLIGHT. */
  control: SharedArrayBuffer;
  /** Readers wait while POOL_IN_FLIGHT is at least this. */
  maxInFlight: number;
}

/** A reader's message: one prepared trial (`index` into the paths), or why it could not be read. */
export type TrialPrepared = { index: number; prepared: PreparedTrial } | { index: number; error: WorkerErrorInfo };
/** A scorer's message: one trial's result. */
export type TrialJobReply = { index: number; result: TrialResult } | { index: number; error: WorkerErrorInfo };
/** An error as posted by a worker. */
interface WorkerErrorInfo {
  message: string;
  code?: string;
  details?: unknown;
}

const WORKER_URL = new URL('./trial-worker.js', import.meta.url);

/** Threads `evaluateTrialsParallel` would use for `trials` trials with `jobs` asked (0: one per core), this one included. */
function threadCount(trials: number, jobs = 0): number {
  if (!existsSync(fileURLToPath(WORKER_URL))) return 1;
  // Two trials at least: with one there is nothing to overlap.
  return trials < 2 ? 1 : Math.max(1, jobs > 0 ? jobs : availableParallelism());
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

/** An error as a worker posts it (an ImuError keeps its code). */
export function workerErrorInfo(err: unknown): WorkerErrorInfo {
  const e = err as Error & { code?: string; details?: unknown };
  return { message: e.message, code: e.code, details: e.details };
}

/** The error a worker reported, as thrown in it. */
function workerError(e: WorkerErrorInfo): Error {
  return e.code?.startsWith('IMU_ERR_') ? new ImuError(e.code as ImuErrorCode, e.message, e.details as Record<string, unknown> | undefined) : new Error(e.message);
}

/** `evaluateTrials` (trial-evaluation.ts) on `jobs` threads (0: one per core; this one and `jobs` − 1 workers); same results, in the order of `paths`; `onProgress(done)` per trial. */
export async function evaluateTrialsParallel(paths: string[], o: EvalOptions, jobs = 0, onProgress?: (done: number) => void): Promise<{ trials: TrialResult[]; mean: ErrorScore }> {
  const n = threadCount(paths.length, jobs);
  if (n <= 1) return (await import('./trial-evaluation.js')).evaluateTrials(paths, o, onProgress);
  const readers = Math.min(paths.length, Math.ceil(n / 2));
  const scorers = Math.max(1, Math.min(paths.length, n - readers)); // this thread and scorers − 1 workers
  const control = new SharedArrayBuffer(4 * POOL_SLOTS);
  const ctl = new Int32Array(control);
  const base = { options: o, paths, order: largestFirst(paths), control, maxInFlight: 2 * scorers };
  const results: TrialResult[] = new Array(paths.length);
  const queue: Array<{ index: number; prepared: PreparedTrial }> = [];
  const idle: Worker[] = [];
  const workers: Worker[] = [];
  let done = 0;
  let failed: Error | null = null;
  let wake: (() => void) | null = null;
  try {
    await new Promise<void>((resolve, reject) => {
      const fail = (err: Error): void => {
        failed ??= err;
        // No more trials taken: the readers end after the one they are preparing.
        Atomics.store(ctl, POOL_NEXT, paths.length);
        Atomics.notify(ctl, POOL_IN_FLIGHT);
        reject(err);
        wake?.();
      };
      const finished = (index: number, result: TrialResult): void => {
        results[index] = result;
        Atomics.sub(ctl, POOL_IN_FLIGHT, 1);
        Atomics.notify(ctl, POOL_IN_FLIGHT);
        onProgress?.(++done);
        if (done === paths.length) resolve();
        wake?.();
      };
      // Prepared trials go to an idle scorer worker first; this thread takes the rest between its trials.
      const dispatch = (): void => {
        while (queue.length > 0 && idle.length > 0 && failed === null) {
          const job = queue.shift()!;
          idle.pop()!.postMessage(job);
        }
        wake?.();
      };
      const start = (role: TrialWorkerData['role']): Worker => {
        const w = new Worker(WORKER_URL, { workerData: { ...base, role } satisfies TrialWorkerData });
        workers.push(w);
        w.on('error', fail);
        w.on('exit', (code) => {
          if (code !== 0 && failed === null && done < paths.length) fail(new Error(`eval ${role} worker exited (code ${code}) before the trials were scored`));
        });
        return w;
      };
      for (let i = 0; i < readers; i++) {
        start('reader').on('message', (m: TrialPrepared) => {
          if ('error' in m) fail(workerError(m.error));
          else {
            queue.push(m);
            dispatch();
          }
        });
      }
      for (let i = 1; i < scorers; i++) {
        const w = start('scorer');
        w.on('message', (r: TrialJobReply) => {
          if ('error' in r) return fail(workerError(r.error));
          idle.push(w);
          finished(r.index, r.result);
          dispatch();
        });
        idle.push(w);
      }
      // This thread scores what no idle worker took, yielding between trials so that messages come in.
      void (async () => {
        const { evaluatePrepared } = await import('./trial-evaluation.js');
        while (failed === null && done < paths.length) {
          const job = queue.shift();
          if (job === undefined) {
            await new Promise<void>((r) => (wake = r));
            wake = null;
            continue;
          }
          finished(job.index, evaluatePrepared(job.prepared, o));
          await new Promise<void>((r) => setImmediate(r));
        }
      })().catch((err: Error) => fail(err));
    });
  } finally {
    await Promise.all(workers.map((w) => w.terminate()));
  }
  return { trials: results, mean: meanScore(results.map((t) => t.score)) };
}
