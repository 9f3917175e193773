/**
 * Frame mapping between the server's ENU quaternions and the three.js scene. Pure functions, no
 * three.js import, so the mapping is unit-tested in Node (test/web/frame-mapping.test.ts).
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
 * Returned quaternions are three.js order `[x, y, z, w]`, ready for `Quaternion.set(...q)`.
 */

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
 * Rotates vector `v` by a three.js-order quaternion `[x, y, z, w]`.
 * @param {ArrayLike<number>} q [x, y, z, w]
 * @param {ArrayLike<number>} v [x, y, z]
 * @returns {number[]} rotated [x, y, z]
 */
export function rotateVec(q, v) {
  const qx = q[0];
  const qy = q[1];
  const qz = q[2];
  const qw = q[3];
  // t = 2 (q_vec × v); v' = v + w t + q_vec × t
  const tx = 2 * (qy * v[2] - qz * v[1]);
  const ty = 2 * (qz * v[0] - qx * v[2]);
  const tz = 2 * (qx * v[1] - qy * v[0]);
  return [
    v[0] + qw * tx + (qy * tz - qz * ty),
    v[1] + qw * ty + (qz * tx - qx * tz),
    v[2] + qw * tz + (qx * ty - qy * tx),
  ];
}

/**
 * Hamilton product a ⊗ b of three.js-order quaternions `[x, y, z, w]`.
 * @param {ArrayLike<number>} a [x, y, z, w]
 * @param {ArrayLike<number>} b [x, y, z, w]
 * @returns {number[]} [x, y, z, w]
 */
export function multiplyXyzw(a, b) {
  const [ax, ay, az, aw] = [a[0], a[1], a[2], a[3]];
  const [bx, by, bz, bw] = [b[0], b[1], b[2], b[3]];
  return [
    aw * bx + ax * bw + ay * bz - az * by,
    aw * by - ax * bz + ay * bw + az * bx,
    aw * bz + ax * by - ay * bx + az * bw,
    aw * bw - ax * bx - ay * by - az * bz,
  ];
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
  const nose = rotateVec(qThree, [1, 0, 0]);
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
 * roll about the nose. Pitch is clamped at ±90° (gimbal lock: yaw and roll then share the turn).
 * @param {ArrayLike<number>} q [w, x, y, z]
 * @returns {{yaw: number, pitch: number, roll: number}} degrees
 */
export function eulerZyxDeg(q) {
  const w = q[0];
  const x = q[1];
  const y = q[2];
  const z = q[3];
  const r2d = 180 / Math.PI;
  const sp = Math.max(-1, Math.min(1, 2 * (w * y - z * x)));
  return {
    yaw: Math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)) * r2d,
    pitch: Math.asin(sp) * r2d,
    roll: Math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)) * r2d,
  };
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
