/**
 * The VR view on a page of its own (`/vr.html`), for a second screen or a phone in a viewer.
 * Structure as in the three.js examples: init(), onWindowResize(), animate() via
 * renderer.setAnimationLoop. Messages only store the newest orientation; animate() does the
 * per-frame work (prediction, camera, drawing) at display rate, whatever the message rate.
 */
import * as THREE from 'three';
import { BridgeSocket, bridgeUrl, tokenQuery } from './ws-client.js';
import { VrView } from './vr-view.js';
import { VrHud } from './vr-hud.js';
import { VrControls, vrOptionsFromQuery } from './vr-controls.js';
import { showVrLink } from './vr-link.js';
import { isLoopbackName } from './clock-offset.js';

/** @type {THREE.WebGLRenderer} */ let renderer;
/** @type {VrView} */ let view;
/** @type {VrHud} */ let hud;
/** @type {VrControls} */ let controls;
/** @type {HTMLElement} */ let host;
/** @type {HTMLElement} */ let status;

/** Test hook (test/web/vr-view.test.ts reads it). */
const hook = {
  get view() {
    return view;
  },
  /** three.js, for tests that build a texture in the page (the lens pass test pattern). */
  THREE,
  messages: 0,
  orientations: 0,
  connected: false,
};
/** @type {any} */ (window).__vr = hook;

init();

function init() {
  host = /** @type {HTMLElement} */ (document.getElementById('vr-host'));
  status = /** @type {HTMLElement} */ (document.getElementById('vr-status'));
  // Back to the main page with this page's access token (network binds).
  /** @type {HTMLAnchorElement} */ (document.querySelector('.vr-back')).href = `/${tokenQuery()}`;
  renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
  host.prepend(renderer.domElement);

  view = new VrView({ sameClock: isLoopbackName(location.hostname) });
  const preset = vrOptionsFromQuery(location.search);
  hud = new VrHud(host);
  controls = new VrControls(view, { panelParent: host, fullscreenTarget: document.documentElement, isActive: () => true, hud });
  controls.apply(() => {
    view.setParams(preset.params);
    view.setSettings(preset.settings);
  });
  // Settings open on a desk screen, folded away in the stereo modes (a phone in a viewer).
  controls.setOpen(view.settings.mode === 'mono');
  void showVrLink(/** @type {HTMLElement} */ (controls.linkBox));

  const socket = new BridgeSocket(bridgeUrl(), {
    onMessage: (msg) => {
      hook.messages++;
      if (msg.type !== 'orientation') return;
      view.setMessage(msg, performance.timeOrigin + performance.now());
      hook.orientations++;
    },
    onState: (state, info) => {
      hook.connected = state === 'open';
      status.hidden = state === 'open' && view.latest !== null;
      if (state === 'open') status.textContent = 'Connected, waiting for samples…';
      else if (state === 'closed') status.textContent = `Bridge offline, reconnecting in ${((info.delayMs ?? 0) / 1000).toFixed(1)} s…`;
    },
  });
  window.addEventListener('resize', onWindowResize);
  new ResizeObserver(onWindowResize).observe(host);
  onWindowResize();
  socket.connect();
  renderer.setAnimationLoop(animate);
}

function onWindowResize() {
  const w = host.clientWidth;
  const h = host.clientHeight;
  if (w === 0 || h === 0) return;
  renderer.setSize(w, h);
  view.setSize(w, h, renderer.getPixelRatio());
}

function animate() {
  view.render(renderer);
  if (view.latest && !status.hidden && hook.connected) status.hidden = true;
  hud.update(view, performance.now());
}
