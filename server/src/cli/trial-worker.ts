/**
 * Worker thread of {@link evaluateTrialsParallel}: takes trials from the shared counter of its
 * {@link TrialWorkerData} until none is left, reads and scores each, and posts one message per
 * trial (`{ index, result }` or `{ index, error }`), then ends. Runs only as a worker (from dist/;
 * see trial-pool.ts).
 */
import { parentPort, workerData } from 'node:worker_threads';
import { readTrial } from '../dataset/trial-reader.js';
import { evaluateTrial } from './trial-evaluation.js';
import type { TrialJobReply, TrialWorkerData } from './trial-pool.js';

const port = parentPort;
if (port === null) throw new Error('trial-worker.js runs only as a worker thread');
const data = workerData as TrialWorkerData;
const next = new Int32Array(data.next);
for (let k = Atomics.add(next, 0, 1); k < data.order.length; k = Atomics.add(next, 0, 1)) {
  const index = data.order[k];
  let reply: TrialJobReply;
  try {
    reply = { index, result: evaluateTrial(readTrial(data.paths[index]), data.options) };
  } catch (err) {
    const e = err as Error & { code?: string; details?: unknown };
    reply = { index, error: { message: e.message, code: e.code, details: e.details } };
  }
  port.postMessage(reply);
}
