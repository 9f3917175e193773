/**
 * Comparison view: the main filter and each comparison filter (`orientation.compare`) drawn side
 * by side as small heads on the same stream, one scissored viewport per filter on the main canvas.
 */
import * as THREE from 'three';
import { createHead } from './head-model.js';
import { addLights } from './world.js';
import { enuQuatToThree, eulerZyxDeg } from './frame-mapping.js';

const ACCENTS = [0x4fb3ff, 0xf5b642, 0xc792ea, 0x4fd6c8, 0xff8a65, 0x9ccc65, 0xf06292];
const HEAD_Y = 0.75;
/** Scratch for the per-frame product offset ⊗ orientation. */
const Q_TURN = new THREE.Quaternion();

export class CompareView {
  /** @param {HTMLElement} labelsHost overlay element over the canvas for the names */
  constructor(labelsHost) {
    this.labelsHost = labelsHost;
    this.scene = new THREE.Scene();
    addLights(this.scene);
    const grid = new THREE.GridHelper(2.4, 12, 0x3a4656, 0x232b36);
    this.scene.add(grid);
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.05, 50);
    /** @type {Map<string, THREE.Group>} */
    this.heads = new Map();
    /** @type {string[]} names in display order, main filter first */
    this.names = [];
    /** @type {Map<string, number[]>} newest server quaternion per name */
    this.quats = new Map();
    this.mainName = '';
    /** @type {Map<string, HTMLElement>} */
    this.labels = new Map();
    this.layoutKey = '';
  }

  /**
   * Takes the newest orientation message (cheap: stores references only).
   * @param {import('./wire.js').OrientationMessage} msg
   */
  update(msg) {
    this.mainName = msg.filter;
    this.quats.set(this.mainName, msg.q);
    const names = [this.mainName];
    if (msg.compare) {
      for (const [name, q] of Object.entries(msg.compare)) {
        if (name === this.mainName) continue;
        names.push(name);
        this.quats.set(name, q);
      }
    }
    if (names.join('\n') !== this.names.join('\n')) this.names = names;
  }

  /** @param {string} name */
  head(name) {
    let h = this.heads.get(name);
    if (!h) {
      h = createHead({ accent: ACCENTS[this.heads.size % ACCENTS.length] });
      h.position.y = HEAD_Y;
      h.scale.setScalar(0.8);
      this.scene.add(h);
      this.heads.set(name, h);
    }
    return h;
  }

  /**
   * Cells of a near-square grid over a w × h area.
   * @param {number} n
   * @param {number} w
   * @param {number} h
   */
  static cells(n, w, h) {
    const cols = Math.ceil(Math.sqrt((n * w) / h)) || 1;
    const rows = Math.ceil(n / cols);
    const cw = w / cols;
    const ch = h / rows;
    return Array.from({ length: n }, (_, i) => ({ x: (i % cols) * cw, y: Math.floor(i / cols) * ch, w: cw, h: ch }));
  }

  /**
   * Draws all heads, one viewport each.
   * @param {THREE.WebGLRenderer} renderer
   * @param {THREE.PerspectiveCamera} mainCamera whose viewing direction the cells share
   * @param {THREE.Vector3} target orbit target of the main camera
   * @param {number[]} yawOffset [x, y, z, w] recenter offset
   * @param {boolean} refreshLabels update the per-head readouts this frame
   */
  render(renderer, mainCamera, target, yawOffset, refreshLabels) {
    const size = renderer.getSize(new THREE.Vector2());
    const names = this.names.length ? this.names : ['—'];
    const cells = CompareView.cells(names.length, size.x, size.y);
    const dir = new THREE.Vector3().subVectors(mainCamera.position, target).normalize();
    this.syncLabels(names, cells);
    // The drawing buffer is preserved (for tests/screenshots): clear what the last view left.
    renderer.setScissorTest(false);
    renderer.setViewport(0, 0, size.x, size.y);
    renderer.clear();
    renderer.setScissorTest(true);
    for (const h of this.heads.values()) h.visible = false;
    names.forEach((name, i) => {
      const c = cells[i];
      const q = this.quats.get(name);
      const head = this.head(name);
      head.visible = true;
      if (q) {
        head.quaternion.fromArray(yawOffset).multiply(Q_TURN.fromArray(enuQuatToThree(q)));
      }
      const vy = size.y - c.y - c.h;
      renderer.setViewport(c.x, vy, c.w, c.h);
      renderer.setScissor(c.x, vy, c.w, c.h);
      this.camera.aspect = c.w / c.h;
      // Far enough that the head fits the narrower side of the cell.
      const dist = 3.4 / Math.min(1, this.camera.aspect);
      this.camera.position.set(0, HEAD_Y, 0).addScaledVector(dir, dist);
      this.camera.lookAt(0, HEAD_Y, 0);
      this.camera.updateProjectionMatrix();
      renderer.render(this.scene, this.camera);
      head.visible = false;
      if (refreshLabels && q) {
        const e = eulerZyxDeg(q);
        const sub = this.labels.get(name)?.querySelector('.sub');
        if (sub) sub.textContent = `yaw ${e.yaw.toFixed(1)}°  pitch ${e.pitch.toFixed(1)}°  roll ${e.roll.toFixed(1)}°`;
      }
    });
    renderer.setScissorTest(false);
    renderer.setViewport(0, 0, size.x, size.y);
  }

  /**
   * Keeps one label per cell, positioned over it.
   * @param {string[]} names
   * @param {{x: number, y: number, w: number, h: number}[]} cells
   */
  syncLabels(names, cells) {
    const key = `${names.join('\n')}|${cells.map((c) => `${c.x},${c.y},${c.w},${c.h}`).join(';')}`;
    if (key === this.layoutKey) return;
    this.layoutKey = key;
    this.labelsHost.replaceChildren();
    this.labels.clear();
    names.forEach((name, i) => {
      const c = cells[i];
      const border = document.createElement('div');
      border.className = 'compare-cell-border';
      const el = document.createElement('div');
      el.className = `compare-label${name === this.mainName ? ' main' : ''}`;
      el.dataset.filter = name;
      el.textContent = name === this.mainName ? `${name} (main)` : name;
      const sub = document.createElement('span');
      sub.className = 'sub';
      sub.textContent = names.length === 1 ? 'tick filters under "Compare filters" to add them here' : '';
      el.append(sub);
      for (const box of [border, el]) {
        box.style.left = `${c.x}px`;
        box.style.top = `${c.y}px`;
        box.style.width = `${c.w}px`;
        box.style.height = `${c.h}px`;
      }
      this.labelsHost.append(border, el);
      this.labels.set(name, el);
    });
  }

  clearLabels() {
    this.labelsHost.replaceChildren();
    this.labels.clear();
    this.layoutKey = '';
  }
}
