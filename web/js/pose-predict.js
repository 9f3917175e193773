/**
 * Per-frame pose prediction on the page: the newest orientation message's quaternion carried
 * forward by its body rate over the horizon, q ⊗ exp(½·ω·h), the constant-rate case of the
 * server's predictOrientation (server/src/fusion/predictor.ts; test/web/pose-predict.test.ts
 * checks the two agree). Pure functions; the product is three.js's.
 */
import * as THREE from 'three';
import { enuQuatToThree } from './frame-mapping.js';

const step = [0, 0, 0, 1];
const base = [0, 0, 0, 1];
const qBase = new THREE.Quaternion();
const qStep = new THREE.Quaternion();

/**
 * The orientation `q` (server order [w, x, y, z], ENU, sensor-to-earth) extrapolated by
 * `horizonS` s at the body rate `rate` (rad/s, sensor frame), returned in three.js order
 * [x, y, z, w] through the page's frame mapping. A missing or non-finite rate or horizon gives
 * the unpredicted orientation.
 * @param {ArrayLike<number>} q [w, x, y, z]
 * @param {ArrayLike<number> | null | undefined} rate [x, y, z] rad/s, sensor frame
 * @param {number} horizonS s
 * @returns {number[]} [x, y, z, w], three.js world
 */
export function predictThree(q, rate, horizonS) {
  enuQuatToThree(q, base);
  if (!rate || !(horizonS > 0) || !Number.isFinite(horizonS)) return base.slice();
  const rx = rate[0] * horizonS;
  const ry = rate[1] * horizonS;
  const rz = rate[2] * horizonS;
  if (!Number.isFinite(rx) || !Number.isFinite(ry) || !Number.isFinite(rz)) return base.slice();
  const angle = Math.sqrt(rx * rx + ry * ry + rz * rz);
  // sin(a/2)/a, with its series near 0 (no division by a tiny angle).
  const k = angle < 1e-8 ? 0.5 - (angle * angle) / 48 : Math.sin(angle / 2) / angle;
  // The step in ENU order [w, x, y, z], mapped like any quaternion: m·(q⊗δ)·m* = (m·q·m*)⊗(m·δ·m*).
  enuQuatToThree([Math.cos(angle / 2), rx * k, ry * k, rz * k], step);
  return qBase.fromArray(base).multiply(qStep.fromArray(step)).toArray();
}
