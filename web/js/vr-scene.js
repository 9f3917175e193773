/**
 * The VR view's world, built for depth cues: a ground grid to the horizon, objects at several
 * distances (near posts, a ring of columns, far towers), a marker at each compass point, lit by a
 * sky/ground hemisphere and a sun. three.js coordinates, metres (E = +x, Up = +y, N = −z; see
 * frame-mapping.js). The viewer stands at the origin, eyes EYE_HEIGHT_M above the ground.
 */
import * as THREE from 'three';
import { enuVecToThree } from './frame-mapping.js';
import { makeLabel } from './world.js';

/** Eye height of a standing viewer, m. */
export const EYE_HEIGHT_M = 1.6;

const SKY = 0x9cc4e8;
const GROUND = 0x3d4a3a;

/**
 * Builds the scene (background and fog included).
 * @returns {THREE.Scene}
 */
export function createVrScene() {
  const scene = new THREE.Scene();
  scene.name = 'vr-scene';
  scene.background = new THREE.Color(SKY);
  // Aerial perspective: far objects fade towards the sky colour (a depth cue of its own).
  scene.fog = new THREE.Fog(SKY, 25, 90);

  scene.add(new THREE.HemisphereLight(0xdfefff, 0x4a4032, 1.6));
  const sun = new THREE.DirectionalLight(0xfff3dd, 2.4);
  sun.position.set(20, 35, 12);
  scene.add(sun);

  const ground = new THREE.Mesh(new THREE.PlaneGeometry(400, 400), new THREE.MeshStandardMaterial({ color: GROUND, roughness: 1 }));
  ground.rotation.x = -Math.PI / 2;
  ground.name = 'ground';
  scene.add(ground);
  // 1 m grid near the viewer, 10 m grid out to the fog.
  const fine = new THREE.GridHelper(40, 40, 0x6f7f6a, 0x56644f);
  fine.position.y = 0.002;
  scene.add(fine);
  const coarse = new THREE.GridHelper(200, 20, 0x8a9a84, 0x6f7f6a);
  coarse.position.y = 0.004;
  scene.add(coarse);

  const palette = [0xe4572e, 0x4c9f70, 0x3b7dd8, 0xf3a712, 0x9b5de5, 0x29b6b0];
  const mat = (/** @type {number} */ i) => new THREE.MeshStandardMaterial({ color: palette[i % palette.length], roughness: 0.55, metalness: 0.05 });

  // Near: posts 1.5–3 m away at eye height, so stereo disparity and head motion show depth.
  const near = [
    [1.6, -1.8], [-1.8, -2.4], [2.6, 0.9], [-2.2, 1.6], [0.4, 2.8], [0.2, -3.2],
  ];
  near.forEach(([x, z], i) => {
    const post = new THREE.Mesh(new THREE.BoxGeometry(0.25, 1.4, 0.25), mat(i));
    post.position.set(x, 0.7, z);
    scene.add(post);
    const ball = new THREE.Mesh(new THREE.SphereGeometry(0.18, 24, 16), mat(i + 2));
    ball.position.set(x, 1.58, z);
    scene.add(ball);
  });

  // Middle: a ring of columns 8 m out, one every 30°.
  for (let i = 0; i < 12; i++) {
    const a = (i / 12) * Math.PI * 2 + Math.PI / 12;
    const col = new THREE.Mesh(new THREE.CylinderGeometry(0.35, 0.35, 3, 20), mat(i));
    col.position.set(8 * Math.cos(a), 1.5, 8 * Math.sin(a));
    scene.add(col);
  }

  // Far: towers 30–60 m away, small in angle, fogged.
  for (let i = 0; i < 8; i++) {
    const a = (i / 8) * Math.PI * 2;
    const r = 30 + 10 * (i % 4);
    const h = 6 + 3 * (i % 3);
    const tower = new THREE.Mesh(new THREE.BoxGeometry(3, h, 3), mat(i + 1));
    tower.position.set(r * Math.cos(a), h / 2, r * Math.sin(a));
    scene.add(tower);
  }

  // Compass markers 5 m out at eye height: look north and you see N.
  const compass = [
    { t: 'N', enu: [0, 1, 0], c: '#5ad17a' },
    { t: 'E', enu: [1, 0, 0], c: '#ff6b6b' },
    { t: 'S', enu: [0, -1, 0], c: '#e8edf2' },
    { t: 'W', enu: [-1, 0, 0], c: '#e8edf2' },
  ];
  for (const { t, enu, c } of compass) {
    const p = enuVecToThree(enu);
    const label = makeLabel(t, c, 0.6);
    label.position.set(p[0] * 5, EYE_HEIGHT_M, p[2] * 5);
    scene.add(label);
  }
  return scene;
}
