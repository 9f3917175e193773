/** Scores orientation prediction: the estimate pushed `horizon` ahead against the reference `horizon` later. */
import { quatSlerp, type Quat } from '../math/quat.js';
import { DampedAccelerationPredictor } from '../fusion/predictor.js';
import type { Vec3 } from '../math/vec3.js';
import { scoreQuats, type ErrorScore } from '../dataset/broad-metric.js';
import type { Trial } from '../dataset/trial-reader.js';
import type { FilterRun } from './sample-series.js';

/** The reference at `t_i + horizonS` (slerp between rows) and the mask of rows where it exists and is scored. */
export function shiftedReference(trial: Pick<Trial, 'length' | 't' | 'quat' | 'movement'>, horizonS: number): { ref: Float64Array; mask: Uint8Array } {
  const n = trial.length;
  const ref = new Float64Array(4 * n).fill(NaN);
  const mask = new Uint8Array(n);
  const a: Quat = [1, 0, 0, 0];
  const b: Quat = [1, 0, 0, 0];
  const q: Quat = [1, 0, 0, 0];
  let j = 0;
  for (let i = 0; i < n; i++) {
    const target = trial.t[i] + horizonS;
    while (j + 1 < n && trial.t[j + 1] <= target) j++;
    if (j + 1 >= n) break;
    const span = trial.t[j + 1] - trial.t[j];
    const f = span > 0 ? (target - trial.t[j]) / span : 0;
    for (let c = 0; c < 4; c++) {
      a[c] = trial.quat[4 * j + c];
      b[c] = trial.quat[4 * (j + 1) + c];
    }
    if (!Number.isFinite(a[0]) || !Number.isFinite(b[0])) continue;
    quatSlerp(a, b, f, q);
    ref.set(q, 4 * i);
    mask[i] = trial.movement[i];
  }
  return { ref, mask };
}

/** Prediction score of a filter run, deg: with prediction, without (the estimate as is), and the error removed. */
export interface PredictionScore {
  horizon_ms: number;
  predicted: ErrorScore;
  unpredicted: ErrorScore;
  /** unpredicted.total_deg − predicted.total_deg */
  removed_deg: number;
}

/** Predicts every estimate `horizonMs` ahead from its rate and damped angular acceleration (as the pipeline does) and scores both ways. */
export function scorePrediction(run: FilterRun, trial: Pick<Trial, 'length' | 't' | 'quat' | 'movement'>, horizonMs: number, sixD: boolean): PredictionScore {
  const h = horizonMs / 1000;
  const n = trial.length;
  const pred = new Float64Array(4 * n);
  const q: Quat = [1, 0, 0, 0];
  const r: Vec3 = [0, 0, 0];
  const predictor = new DampedAccelerationPredictor();
  for (let i = 0; i < n; i++) {
    for (let c = 0; c < 4; c++) q[c] = run.quats[4 * i + c];
    for (let c = 0; c < 3; c++) r[c] = run.rates[3 * i + c];
    predictor.update(r, i > 0 ? trial.t[i] - trial.t[i - 1] : 0);
    predictor.predict(q, r, h, q);
    pred.set(q, 4 * i);
  }
  const { ref, mask } = shiftedReference(trial, h);
  const predicted = scoreQuats(pred, ref, mask, { sixD });
  const unpredicted = scoreQuats(run.quats, ref, mask, { sixD });
  return { horizon_ms: horizonMs, predicted, unpredicted, removed_deg: unpredicted.total_deg - predicted.total_deg };
}
