/**
 * The lens pre-distortion pass: each eye's view is rendered into a texture, then drawn into its
 * half of the canvas through a fragment shader that samples the texture at the output point's
 * offset from the lens centre scaled by 1 + K1·r² + K2·r⁴ (r in units of the lens–screen
 * distance). Sampling farther out squeezes the picture towards the centre (barrel), which the
 * viewer's magnifying lenses (pincushion) undo. Outside the rendered view the output is black.
 */
import * as THREE from 'three';
import { lensCenterUv } from './viewer-optics.js';

const VERTEX = /* glsl */ `
varying vec2 vUv;
void main() {
  vUv = uv;
  gl_Position = vec4(position.xy, 0.0, 1.0);
}`;

const FRAGMENT = /* glsl */ `
uniform sampler2D map;
uniform vec2 center;
uniform vec2 viewportMm;
uniform vec2 K;
uniform float lensScreenMm;
varying vec2 vUv;
void main() {
  vec2 d = vUv - center;
  float r = length(d * viewportMm) / lensScreenMm;
  float r2 = r * r;
  vec2 uv = center + d * (1.0 + K.x * r2 + K.y * r2 * r2);
  if (uv.x < 0.0 || uv.x > 1.0 || uv.y < 0.0 || uv.y > 1.0) {
    gl_FragColor = vec4(0.0, 0.0, 0.0, 1.0);
  } else {
    gl_FragColor = texture2D(map, uv);
  }
  #include <colorspace_fragment>
}`;

export class LensDistortionPass {
  constructor() {
    /** Render targets of the left and right eye. */
    this.targets = [new THREE.WebGLRenderTarget(1, 1, { depthBuffer: true }), new THREE.WebGLRenderTarget(1, 1, { depthBuffer: true })];
    this.camera = new THREE.OrthographicCamera(-1, 1, 1, -1, 0, 1);
    this.materials = this.targets.map(
      (t) =>
        new THREE.ShaderMaterial({
          uniforms: {
            map: { value: t.texture },
            center: { value: new THREE.Vector2(0.5, 0.5) },
            viewportMm: { value: new THREE.Vector2(1, 1) },
            K: { value: new THREE.Vector2(0, 0) },
            lensScreenMm: { value: 1 },
          },
          vertexShader: VERTEX,
          fragmentShader: FRAGMENT,
          depthTest: false,
          depthWrite: false,
        }),
    );
    this.scenes = this.materials.map((m) => {
      const s = new THREE.Scene();
      const quad = new THREE.Mesh(new THREE.PlaneGeometry(2, 2), m);
      quad.frustumCulled = false;
      s.add(quad);
      return s;
    });
    /** @type {THREE.Texture | null} a texture drawn instead of both eyes' views (tests). */
    this.override = null;
  }

  /**
   * Sizes the eye textures, device px.
   * @param {number} width one eye's width
   * @param {number} height
   */
  setSize(width, height) {
    for (const t of this.targets) t.setSize(Math.max(1, Math.round(width)), Math.max(1, Math.round(height)));
  }

  /**
   * Loads the viewer parameters into both eyes' uniforms.
   * @param {import('./viewer-optics.js').ViewerParams} p
   */
  setParams(p) {
    this.materials.forEach((m, i) => {
      const c = lensCenterUv(p, i === 0 ? -1 : 1);
      m.uniforms.center.value.set(c[0], c[1]);
      m.uniforms.viewportMm.value.set(p.screenWidthMm / 2, p.screenHeightMm);
      m.uniforms.K.value.set(p.k1, p.k2);
      m.uniforms.lensScreenMm.value = p.lensScreenMm;
    });
  }

  /**
   * Draws both eyes' textures, distorted, into the canvas halves (CSS px).
   * @param {THREE.WebGLRenderer} renderer
   * @param {number} width canvas width
   * @param {number} height canvas height
   */
  render(renderer, width, height) {
    const half = width / 2;
    renderer.setRenderTarget(null);
    renderer.setScissorTest(true);
    for (let i = 0; i < 2; i++) {
      this.materials[i].uniforms.map.value = this.override ?? this.targets[i].texture;
      renderer.setViewport(i * half, 0, half, height);
      renderer.setScissor(i * half, 0, half, height);
      renderer.render(this.scenes[i], this.camera);
    }
    renderer.setScissorTest(false);
    renderer.setViewport(0, 0, width, height);
  }

  dispose() {
    for (const t of this.targets) t.dispose();
    for (const m of this.materials) m.dispose();
  }
}
