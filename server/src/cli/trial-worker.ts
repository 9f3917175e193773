/**
 * Worker thread of {@link evaluateTrialsParallel} (trial-pool.ts), in one of two roles. A reader
 * takes trials from the shared counter until none is left, waiting while enough prepared trials
 * are in flight, and posts each prepared trial (`{ index, prepared }` or `{ index, error }`), then
 * ends. A scorer scores each prepared trial it is sent and posts `{ index, result }` or
 * `{ index, error }`. Runs only as a worker (from dist/; see trial-pool.ts).
 */
import { parentPort, workerData } from 'node:worker_threads';
import { evaluatePrepared, prepareTrial, type PreparedTrial } from './trial-evaluation.js';
import { POOL_IN_FLIGHT, POOL_NEXT, workerErrorInfo, type TrialJobReply, type TrialPrepared, type TrialWorkerData } from './trial-pool.js';

/** Longest wait for a free slot before the counter is read again, ms (the pool may have given up meanwhile). */
const WAIT_MS = 200;

const port = parentPort;
if (port === null) throw new Error('trial-worker.js runs only as a worker thread');
const data = workerData as TrialWorkerData;

if (data.role === 'reader') {
  const ctl = new Int32Array(data.control);
  for (;;) {
    let inFlight: number;
    while ((inFlight = Atomics.load(ctl, POOL_IN_FLIGHT)) >= data.maxInFlight && Atomics.load(ctl, POOL_NEXT) < data.order.length) {
      Atomics.wait(ctl, POOL_IN_FLIGHT, inFlight, WAIT_MS);
    }
    const k = Atomics.add(ctl, POOL_NEXT, 1);
    if (k >= data.order.length) break;
    const index = data.order[k];
    Atomics.add(ctl, POOL_IN_FLIGHT, 1);
    let m: TrialPrepared;
    try {
      m = { index, prepared: prepareTrial(data.paths[index], data.options) };
    } catch (err) {
      m = { index, error: workerErrorInfo(err) };
    }
    port.postMessage(m);
  }
} else {
  port.on('message', (job: { index: number; prepared: PreparedTrial }) => {
    let reply: TrialJobReply;
    try {
      reply = { index: job.index, result: evaluatePrepared(job.prepared, data.options) };
    } catch (err) {
      reply = { index: job.index, error: workerErrorInfo(err) };
    }
    port.postMessage(reply);
  });
}
