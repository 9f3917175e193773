/**
 * The VR view as a tab of the main page: built on first use, drawn with the page's renderer into
 * its viewport, with its figures and panel shown only while the tab is active.
 */
import { VrView } from './vr-view.js';
import { VrHud } from './vr-hud.js';
import { VrControls } from './vr-controls.js';
import { showVrLink } from './vr-link.js';
import { isLoopbackName } from './clock-offset.js';
import { tokenQuery } from './ws-client.js';

export class VrTab {
  /** @param {HTMLElement} viewport the element the view fills (fullscreen target, overlay parent) */
  constructor(viewport) {
    this.viewport = viewport;
    this.shown = false;
    /** @type {VrView | null} */ this.view = null;
    /** @type {VrHud | null} */ this.hud = null;
    /** @type {VrControls | null} */ this.controls = null;
    this.width = 1;
    this.height = 1;
    this.pixelRatio = 1;
  }

  /** @param {boolean} on */
  show(on) {
    this.shown = on;
    if (on && this.view === null) this.build();
    if (this.controls) this.controls.panel.hidden = !on;
    this.hud?.setVisible(on);
    if (on) this.view?.resetFrameClock();
  }

  build() {
    const view = new VrView({ sameClock: isLoopbackName(location.hostname) });
    view.setSize(this.width, this.height, this.pixelRatio);
    const hud = new VrHud(this.viewport);
    const controls = new VrControls(view, { panelParent: this.viewport, fullscreenTarget: this.viewport, isActive: () => this.shown, hud });
    const own = document.createElement('a');
    own.href = `/vr.html${tokenQuery()}`;
    own.target = '_blank';
    own.rel = 'noopener';
    own.id = 'vr-own-window';
    own.textContent = 'Open the VR view in its own window (second screen) ↗';
    controls.details?.append(own);
    void showVrLink(/** @type {HTMLElement} */ (controls.linkBox));
    this.view = view;
    this.hud = hud;
    this.controls = controls;
  }

  /**
   * Stores the newest orientation message (cheap; drawing happens in render()).
   * @param {import('./wire.js').OrientationMessage} msg
   */
  setMessage(msg) {
    this.view?.setMessage(msg, performance.timeOrigin + performance.now());
  }

  /**
   * @param {number} width CSS px
   * @param {number} height CSS px
   * @param {number} pixelRatio
   */
  setSize(width, height, pixelRatio) {
    this.width = width;
    this.height = height;
    this.pixelRatio = pixelRatio;
    this.view?.setSize(width, height, pixelRatio);
  }

  /**
   * One frame of the tab.
   * @param {import('three').WebGLRenderer} renderer
   */
  render(renderer) {
    if (!this.view) return;
    this.view.render(renderer);
    this.hud?.update(this.view, performance.now());
  }
}
