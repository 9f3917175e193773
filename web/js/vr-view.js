/**
 * The head-tracked VR view: a camera rig at the viewer's eye height whose orientation is the
 * newest tracked orientation, predicted on the page by the horizon each frame, drawn in one of
 * three modes: `mono` (one camera), `stereo` (side by side, one off-axis camera per eye, IPD
 * apart) or `lens` (stereo pre-distorted for the viewer's lenses). Messages only store the newest
 * state (setMessage); all work happens in render(), once per frame, whatever the message rate.
 */
import * as THREE from 'three';
import { enuQuatToThree, recenterYawOffset } from './frame-mapping.js';
import { predictThree } from './pose-predict.js';
import { ClockOffset } from './clock-offset.js';
import { DEFAULT_VIEWER_PARAMS, checkViewerParams, eyeFrustum } from './viewer-optics.js';
import { LensDistortionPass } from './lens-distortion-pass.js';
import { EYE_HEIGHT_M, createVrScene } from './vr-scene.js';

/** The modes, in the order the mode key cycles through them. */
export const VR_MODES = /** @type {readonly ['mono', 'stereo', 'lens']} */ (Object.freeze(['mono', 'stereo', 'lens']));

/**
 * View settings besides the viewer optics.
 * @typedef {{ mode: 'mono' | 'stereo' | 'lens', predict: boolean, horizonMs: number, monoFovDeg: number }} VrSettings
 */

/** Defaults: prediction on, 20 ms ahead (a typical display pipeline's latency). */
export const DEFAULT_VR_SETTINGS = Object.freeze({ mode: /** @type {'mono'} */ ('mono'), predict: true, horizonMs: 20, monoFovDeg: 70 });

/** Prediction horizon range, ms (as the bridge's own setPredict). */
export const HORIZON_RANGE_MS = Object.freeze({ min: 0, max: 100, step: 5 });

/** Near and far clip planes, m. */
const NEAR_M = 0.05;
const FAR_M = 300;

/**
 * A three.js camera looks along its −z with +y up; the rig's frame is the head model's (nose +x,
 * top +y, left ear −z; frame-mapping.js). This turn (−90° about y) puts the camera's view along
 * the nose and its right (+x) towards the right ear (+z).
 */
const CAMERA_MOUNT = new THREE.Quaternion(0, -Math.SQRT1_2, 0, Math.SQRT1_2);
/** Scratch for the per-frame product offset ⊗ prediction. */
const Q_TURN = new THREE.Quaternion();

export class VrView {
  /**
   * @param {{ sameClock: boolean }} options `sameClock`: the page runs on the bridge's machine
   */
  constructor(options) {
    this.scene = createVrScene();
    /** The head: position at eye height, quaternion = tracked orientation in three.js world. */
    this.rig = new THREE.Group();
    this.rig.name = 'vr-rig';
    this.rig.position.set(0, EYE_HEIGHT_M, 0);
    this.scene.add(this.rig);
    this.mono = new THREE.PerspectiveCamera(DEFAULT_VR_SETTINGS.monoFovDeg, 1, NEAR_M, FAR_M);
    this.mono.name = 'vr-camera-mono';
    this.eyes = [new THREE.PerspectiveCamera(), new THREE.PerspectiveCamera()];
    this.eyes[0].name = 'vr-camera-left';
    this.eyes[1].name = 'vr-camera-right';
    for (const c of [this.mono, ...this.eyes]) {
      c.quaternion.copy(CAMERA_MOUNT);
      this.rig.add(c);
    }
    this.pass = new LensDistortionPass();
    /** @type {import('./viewer-optics.js').ViewerParams} */
    this.params = { ...DEFAULT_VIEWER_PARAMS };
    /** @type {VrSettings} */
    this.settings = { ...DEFAULT_VR_SETTINGS };
    /** @type {any} newest orientation message */
    this.latest = null;
    /** Recenter offset [x, y, z, w] about world Up. */
    this.yawOffset = [0, 0, 0, 1];
    /** @type {any} the message the last recenter was computed from */
    this.recenteredOn = null;
    this.clock = new ClockOffset(options.sameClock);
    this.width = 1;
    this.height = 1;
    this.pixelRatio = 1;
    /** Figures of the last frame (ms): pose age, horizon used, frame interval, CPU time of render(). */
    this.figures = { poseAgeMs: NaN, horizonMs: 0, frameMs: NaN, cpuMs: NaN, fps: 0 };
    /** @type {number[] | null} [x, y, z, w] put on the rig by the last frame */
    this.appliedQuaternion = null;
    /** @type {any} the message the last frame drew */
    this.appliedMessage = null;
    this.frames = 0;
    this.lastFrameMs = NaN;
    this.fpsFrames = 0;
    this.fpsSince = 0;
    this.applyParams();
  }

  /**
   * Stores the newest orientation message (no drawing here).
   * @param {import('./wire.js').OrientationMessage} msg
   * @param {number} receivedMs page time of arrival, epoch ms
   */
  setMessage(msg, receivedMs) {
    this.latest = msg;
    this.clock.note(receivedMs, msg.tHostMs);
  }

  /**
   * Changes viewer parameters; throws RangeError naming the parameter (nothing is changed then).
   * @param {Partial<import('./viewer-optics.js').ViewerParams>} partial
   */
  setParams(partial) {
    const next = checkViewerParams({ ...this.params, ...partial });
    this.params = next;
    this.applyParams();
  }

  /**
   * Changes view settings (mode, prediction, horizon, mono field of view).
   * @param {Partial<VrSettings>} partial
   */
  setSettings(partial) {
    const next = { ...this.settings, ...partial };
    if (!VR_MODES.includes(next.mode)) throw new RangeError(`VR mode must be one of ${VR_MODES.join(', ')}, got ${next.mode}`);
    if (!(next.horizonMs >= HORIZON_RANGE_MS.min && next.horizonMs <= HORIZON_RANGE_MS.max)) {
      throw new RangeError(`prediction horizon must be ${HORIZON_RANGE_MS.min}..${HORIZON_RANGE_MS.max} ms, got ${next.horizonMs}`);
    }
    if (!(next.monoFovDeg >= 20 && next.monoFovDeg <= 120)) throw new RangeError(`mono field of view must be 20..120°, got ${next.monoFovDeg}`);
    this.settings = next;
    this.mono.fov = next.monoFovDeg;
    this.mono.updateProjectionMatrix();
  }

  /** Turns the world about Up so that the current heading becomes the scene's front (north, −z). */
  recenter() {
    if (!this.latest) return;
    this.yawOffset = recenterYawOffset(enuQuatToThree(this.latest.q), [0, 0, -1]);
    this.recenteredOn = this.latest;
  }

  /** Drops the recenter offset: the true heading again. */
  resetHeading() {
    this.yawOffset = [0, 0, 0, 1];
  }

  /**
   * The drawing size, CSS px, and the renderer's pixel ratio.
   * @param {number} width
   * @param {number} height
   * @param {number} pixelRatio
   */
  setSize(width, height, pixelRatio) {
    this.width = width;
    this.height = height;
    this.pixelRatio = pixelRatio;
    this.mono.aspect = width / height;
    this.mono.updateProjectionMatrix();
    this.pass.setSize((width / 2) * pixelRatio, height * pixelRatio);
  }

  /** Eye positions and frusta, and the pass's uniforms, from the parameters. */
  applyParams() {
    const p = this.params;
    const halfIpdM = p.ipdMm / 2000;
    this.eyes.forEach((cam, i) => {
      const eye = i === 0 ? -1 : 1;
      // Left ear is the rig's −z.
      cam.position.set(0, 0, eye * halfIpdM);
      const f = eyeFrustum(p, eye, NEAR_M);
      cam.near = NEAR_M;
      cam.far = FAR_M;
      cam.projectionMatrix.makePerspective(f.left, f.right, f.top, f.bottom, NEAR_M, FAR_M);
      cam.projectionMatrixInverse.copy(cam.projectionMatrix).invert();
    });
    this.pass.setParams(p);
  }

  /**
   * One frame: predicts the pose for now, turns the rig and draws the mode.
   * @param {THREE.WebGLRenderer} renderer
   */
  render(renderer) {
    const t0 = performance.now();
    const nowEpochMs = performance.timeOrigin + t0;
    const horizonMs = this.settings.predict ? this.settings.horizonMs : 0;
    const msg = this.latest;
    if (msg) {
      this.rig.quaternion.fromArray(this.yawOffset).multiply(Q_TURN.fromArray(predictThree(msg.q, msg.rate, horizonMs / 1000)));
      this.appliedQuaternion = this.rig.quaternion.toArray();
      this.appliedMessage = msg;
      this.figures.poseAgeMs = nowEpochMs - this.clock.offsetMs - msg.tHostMs;
    }
    this.figures.horizonMs = horizonMs;
    this.scene.updateMatrixWorld();
    const w = this.width;
    const h = this.height;
    const mode = this.settings.mode;
    if (mode === 'mono') {
      renderer.setViewport(0, 0, w, h);
      renderer.render(this.scene, this.mono);
    } else if (mode === 'stereo') {
      renderer.setScissorTest(true);
      for (let i = 0; i < 2; i++) {
        renderer.setViewport((i * w) / 2, 0, w / 2, h);
        renderer.setScissor((i * w) / 2, 0, w / 2, h);
        renderer.render(this.scene, this.eyes[i]);
      }
      renderer.setScissorTest(false);
      renderer.setViewport(0, 0, w, h);
    } else {
      for (let i = 0; i < 2; i++) {
        renderer.setRenderTarget(this.pass.targets[i]);
        renderer.render(this.scene, this.eyes[i]);
      }
      this.pass.render(renderer, w, h);
    }
    const t1 = performance.now();
    this.figures.cpuMs = t1 - t0;
    if (Number.isFinite(this.lastFrameMs)) this.figures.frameMs = t0 - this.lastFrameMs;
    this.lastFrameMs = t0;
    this.frames++;
    this.fpsFrames++;
    if (t0 - this.fpsSince >= 1000) {
      this.figures.fps = (this.fpsFrames * 1000) / (t0 - this.fpsSince);
      this.fpsFrames = 0;
      this.fpsSince = t0;
    }
  }

  /** Frame interval measured across a pause would be meaningless: forget the last frame time. */
  resetFrameClock() {
    this.lastFrameMs = NaN;
  }

  /** World quaternions [x, y, z, w] and positions of the three cameras as drawn (test hook). */
  cameraPoses() {
    this.scene.updateMatrixWorld();
    /** @param {THREE.Camera} c */
    const pose = (c) => ({ quaternion: c.getWorldQuaternion(new THREE.Quaternion()).toArray(), position: c.getWorldPosition(new THREE.Vector3()).toArray() });
    return { mono: pose(this.mono), left: pose(this.eyes[0]), right: pose(this.eyes[1]) };
  }
}
