/**
 * Frame mapping between the server's ENU quaternions and the three.js scene: pure functions,
 * unit-tested in Node (test/web/frame-mapping.test.ts). Rotations, products and Euler angles are
 * three.js's own (Quaternion, Vector3.applyQuaternion, Euler); only the change of basis is ours.
 *
 * Server: `q = [w, x, y, z]`, Hamilton, sensor-to-earth, earth ENU (x east, y north, z up).
 * three.js world (y up), fixed once for the whole page:
 *   x_three = x_enu (East), y_three = z_enu (Up), z_three = −y_enu (South, so North is −z).
 * That change of basis A is a proper rotation (det +1): a rotation of −90° about x, whose
 * quaternion is m = [cos(−45°), sin(−45°), 0, 0]. Expressing the rotation q in three's basis is
 * the conjugation q_three = m ⊗ q ⊗ m*, applied to a model whose local axes are the sensor axes
 * seen through the same A:
 *   sensor +x (out of the face, nose)   → model local +x
 *   sensor +y (towards the left ear)    → model local −z
 *   sensor +z (out of the top of head)  → model local +y
 * So at q = identity the head stands upright, nose East (+x), left ear North (−z).
 * Returned quaternions are three.js order `[x, y, z, w]`, ready for `Quaternion.fromArray(q)`.
 */
import * as THREE from 'three';

const vScratch = new THREE.Vector3();
const qScratch = new THREE.Quaternion();
const eScratch = new THREE.Euler();

/**
 * Maps a server quaternion `[w, x, y, z]` (ENU) to three.js order `[x, y, z, w]` in the scene.
 * Closed form of m ⊗ q ⊗ m* with m = [√½, −√½, 0, 0]: the vector part (x, y, z) becomes
 * (x, z, −y); the scalar is unchanged. The result is normalised (a non-finite or zero input
 * gives the identity).
 * @param {ArrayLike<number>} q server quaternion [w, x, y, z]
 * @param {number[]} [out] receives [x, y, z, w]
 * @returns {number[]} [x, y, z, w] for three.js
 */
export function enuQuatToThree(q, out = [0, 0, 0, 1]) {
  const w = q[0];
  const x = q[1];
  const y = q[2];
  const z = q[3];
  const n = Math.sqrt(w * w + x * x + y * y + z * z);
  if (!(n > 1e-12) || !Number.isFinite(n)) {
    out[0] = 0;
    out[1] = 0;
    out[2] = 0;
    out[3] = 1;
    return out;
  }
  out[0] = x / n;
  out[1] = z / n;
  out[2] = -y / n;
  out[3] = w / n;
  return out;
}

/**
 * Maps an ENU vector to three.js world coordinates (x, y, z) = (E, Up, −N).
 * @param {ArrayLike<number>} v [east, north, up]
 * @returns {number[]} [x, y, z] in three.js world
 */
export function enuVecToThree(v) {
  return [v[0], v[2], -v[1]];
}

/**
 * Maps a sensor-frame vector to the head model's local frame (nose +x, top +y, left ear −z).
 * @param {ArrayLike<number>} v sensor-frame [x, y, z]
 * @returns {number[]} model-local [x, y, z]
 */
export function sensorVecToModel(v) {
  return [v[0], v[2], -v[1]];
}

/**
 * Yaw offset for "Recenter": a rotation about three's +y (world Up) that turns the head's nose,
 * projected on the floor, towards `toViewer` (a three.js world direction from the head to the
 * camera). A nose pointing straight up or down has no heading; the offset is then the identity.
 * @param {ArrayLike<number>} qThree current head quaternion [x, y, z, w] (three.js world)
 * @param {ArrayLike<number>} toViewer direction head → camera, three.js world
 * @returns {number[]} [x, y, z, w] rotation about +y
 */
export function recenterYawOffset(qThree, toViewer) {
  const nose = vScratch.set(1, 0, 0).applyQuaternion(qScratch.set(qThree[0], qThree[1], qThree[2], qThree[3])).toArray();
  const nn = Math.hypot(nose[0], nose[2]);
  const vn = Math.hypot(toViewer[0], toViewer[2]);
  if (nn < 1e-6 || vn < 1e-6) return [0, 0, 0, 1];
  // Heading about +y: a direction (x, z) has angle atan2(−z, x) (x → −z is +90° about +y).
  const delta = Math.atan2(-toViewer[2], toViewer[0]) - Math.atan2(-nose[2], nose[0]);
  return [0, Math.sin(delta / 2), 0, Math.cos(delta / 2)];
}

/**
 * Euler angles z-y'-x'' (yaw, pitch, roll) in degrees of a server quaternion `[w, x, y, z]`,
 * ENU: yaw counter-clockwise from East about Up, pitch positive nose-down (right-hand about y),
 * roll about the nose. At pitch ±90° (gimbal lock) three.js puts the whole turn into yaw, roll 0.
 * @param {ArrayLike<number>} q [w, x, y, z]
 * @returns {{yaw: number, pitch: number, roll: number}} degrees
 */
export function eulerZyxDeg(q) {
  // In ENU coordinates three's 'ZYX' order is R = Rz(yaw)·Ry(pitch)·Rx(roll): x is roll, y pitch, z yaw.
  eScratch.setFromQuaternion(qScratch.set(q[1], q[2], q[3], q[0]).normalize(), 'ZYX');
  return { yaw: THREE.MathUtils.radToDeg(eScratch.z), pitch: THREE.MathUtils.radToDeg(eScratch.y), roll: THREE.MathUtils.radToDeg(eScratch.x) };
}

/** The head model's local axes, by the sensor axis each one shows. */
export const MODEL_AXES = Object.freeze({
  /** Model-local direction of the nose (sensor +x). */
  nose: Object.freeze([1, 0, 0]),
  /** Model-local direction of the left ear (sensor +y). */
  leftEar: Object.freeze([0, 0, -1]),
  /** Model-local direction of the top of the head (sensor +z). */
  top: Object.freeze([0, 1, 0]),
});
