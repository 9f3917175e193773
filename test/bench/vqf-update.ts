/**
 * Micro-benchmark of the default filter's update (issue 12 item 5): ns per update of VqfFilter in
 * 9D (magnetometer every third sample, as the product's 100 Hz AK8963 under a faster IMU) and 6D
 * on a real trial, and the bytes allocated per update (0 expected): V8's sampling heap profiler,
 * counting objects a minor GC already collected too (a heap-growth check misses garbage, such as a
 * number boxed for a call V8 did not inline). Run alone: `npx tsx test/bench/vqf-update.ts`.
 */
import { Session } from 'node:inspector';
import { readTrial } from '../../server/src/dataset/trial-reader.js';
import { VqfFilter } from '../../server/src/fusion/vqf-filter.js';
import type { Vec3 } from '../../server/src/math/vec3.js';

/** One mode's figures. */
export interface VqfUpdateFigures {
  nsPerUpdate: number;
  /** Bytes allocated per update in the filter's code over the timed run (sampled every 256 B). */
  bytesPerUpdate: number;
}

/** Times `count` updates per mode on the trial at `trialPath` (median of `runs`). */
export function benchVqfUpdate(trialPath: string, count = 1_000_000, runs = 5): { '9D': VqfUpdateFigures; '6D': VqfUpdateFigures } {
  const trial = readTrial(trialPath);
  const n = trial.length;
  const g: Vec3 = [0, 0, 0], a: Vec3 = [0, 0, 0], m: Vec3 = [0, 0, 0];
  const once = (useMag: boolean): VqfUpdateFigures => {
    const f = new VqfFilter();
    const loop = (k0: number, k1: number): void => {
      for (let k = k0; k < k1; k++) {
        const i = k % n;
        g[0] = trial.gyr[3 * i]; g[1] = trial.gyr[3 * i + 1]; g[2] = trial.gyr[3 * i + 2];
        a[0] = trial.acc[3 * i]; a[1] = trial.acc[3 * i + 1]; a[2] = trial.acc[3 * i + 2];
        m[0] = trial.mag[3 * i]; m[1] = trial.mag[3 * i + 1]; m[2] = trial.mag[3 * i + 2];
        f.update(g, a, useMag && i % 3 === 0 ? m : null, 0.0035);
      }
    };
    loop(0, 50_000); // warm-up: JIT and the coefficient set-up
    const t0 = process.hrtime.bigint();
    loop(50_000, 50_000 + count);
    const ns = Number(process.hrtime.bigint() - t0);
    return { nsPerUpdate: ns / count, bytesPerUpdate: allocatedPerCall(() => loop(0, 100_000)) / 100_000 };
  };
  const median = (useMag: boolean): VqfUpdateFigures => {
    const r = Array.from({ length: runs }, () => once(useMag)).sort((x, y) => x.nsPerUpdate - y.nsPerUpdate);
    return r[runs >> 1];
  };
  return { '9D': median(true), '6D': median(false) };
}

/** Bytes `f` allocates in server/src/fusion/ code (sampled, including objects already collected). */
function allocatedPerCall(f: () => void): number {
  const session = new Session();
  session.connect();
  let bytes = 0;
  // The in-process session answers synchronously.
  session.post('HeapProfiler.startSampling', { samplingInterval: 256, includeObjectsCollectedByMinorGC: true, includeObjectsCollectedByMajorGC: true });
  f();
  session.post('HeapProfiler.stopSampling', (err, res) => {
    if (err) throw err;
    const walk = (node: typeof res.profile.head, inFilter: boolean): void => {
      const here = inFilter || node.callFrame.url.includes('/server/src/fusion/');
      if (here) bytes += node.selfSize;
      for (const child of node.children) walk(child, here);
    };
    walk(res.profile.head, false);
  });
  session.disconnect();
  return bytes;
}

if (process.argv[1]?.endsWith('vqf-update.ts')) {
  const r = benchVqfUpdate('data/broad/21_undisturbed_fast_combined.csv.gz');
  for (const mode of ['9D', '6D'] as const) {
    process.stdout.write(`vqf ${mode}: ${r[mode].nsPerUpdate.toFixed(0)} ns/update, ${r[mode].bytesPerUpdate.toFixed(3)} B/update allocated\n`);
  }
}
