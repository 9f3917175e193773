/** Rotation arithmetic for the page tests, from three.js itself (the page uses the same), on three.js-order [x, y, z, w] arrays. */
import * as THREE from 'three';

/** `v` rotated by `q` ([x, y, z, w]). */
export function rotateVec(q: ArrayLike<number>, v: ArrayLike<number>): number[] {
  return new THREE.Vector3(v[0], v[1], v[2]).applyQuaternion(new THREE.Quaternion(q[0], q[1], q[2], q[3])).toArray();
}

/** The Hamilton product a ⊗ b of [x, y, z, w] quaternions. */
export function multiplyXyzw(a: ArrayLike<number>, b: ArrayLike<number>): number[] {
  return new THREE.Quaternion(a[0], a[1], a[2], a[3]).multiply(new THREE.Quaternion(b[0], b[1], b[2], b[3])).toArray();
}
