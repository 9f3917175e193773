/**
 * Optics of a simple head-mounted viewer (a display behind two magnifying lenses, as the course's
 * View-Master style viewer): the viewer parameters with their defaults and ranges, the virtual
 * image the lenses make, each eye's off-axis frustum and the lens centre on the screen. Pure
 * functions, no three.js import, so they are unit-tested in Node (test/web/viewer-optics.test.ts).
 * Derivations in docs/vr-view.md.
 */

/**
 * @typedef {object} ViewerParams
 * @property {number} k1 radial distortion coefficient K1 (radius in units of the lens–screen distance)
 * @property {number} k2 radial distortion coefficient K2
 * @property {number} focalLengthMm lens focal length f, mm
 * @property {number} lensScreenMm lens–screen distance d, mm (d < f: the screen is inside the focal length)
 * @property {number} eyeReliefMm eye–lens distance, mm
 * @property {number} screenWidthMm visible width of the whole screen (both eyes), mm
 * @property {number} screenHeightMm visible height of the screen, mm
 * @property {number} ipdMm interpupillary distance, mm (also the lens spacing)
 */

/** The course viewer's values (EE267 starter code): 5.5" 1920×1080 display, 40 mm lenses. */
export const DEFAULT_VIEWER_PARAMS = Object.freeze({
  k1: 0.34,
  k2: 0.55,
  focalLengthMm: 40,
  lensScreenMm: 39,
  eyeReliefMm: 18,
  screenWidthMm: 132.5,
  screenHeightMm: 74.5,
  ipdMm: 64,
});

/** Accepted range and UI step of each parameter. */
export const VIEWER_PARAM_RANGES = Object.freeze({
  k1: Object.freeze({ min: -1, max: 2, step: 0.01, unit: '' }),
  k2: Object.freeze({ min: -1, max: 2, step: 0.01, unit: '' }),
  focalLengthMm: Object.freeze({ min: 10, max: 100, step: 0.5, unit: 'mm' }),
  lensScreenMm: Object.freeze({ min: 5, max: 99, step: 0.5, unit: 'mm' }),
  eyeReliefMm: Object.freeze({ min: 0, max: 60, step: 1, unit: 'mm' }),
  screenWidthMm: Object.freeze({ min: 30, max: 400, step: 0.5, unit: 'mm' }),
  screenHeightMm: Object.freeze({ min: 20, max: 300, step: 0.5, unit: 'mm' }),
  ipdMm: Object.freeze({ min: 45, max: 80, step: 0.5, unit: 'mm' }),
});

/**
 * Validates a full parameter set: throws with the parameter's name when a value is out of range
 * or the screen is not inside the focal length (no virtual image).
 * @param {ViewerParams} p
 * @returns {ViewerParams} p
 */
export function checkViewerParams(p) {
  for (const [name, r] of Object.entries(VIEWER_PARAM_RANGES)) {
    const v = /** @type {Record<string, number>} */ (/** @type {unknown} */ (p))[name];
    if (typeof v !== 'number' || !Number.isFinite(v) || v < r.min || v > r.max) {
      throw new RangeError(`viewer parameter '${name}' must be a number in ${r.min}..${r.max}${r.unit ? ' ' + r.unit : ''}, got ${v}`);
    }
  }
  if (!(p.lensScreenMm < p.focalLengthMm)) {
    throw new RangeError(`viewer parameter 'lensScreenMm' (${p.lensScreenMm} mm) must be less than 'focalLengthMm' (${p.focalLengthMm} mm): the screen must sit inside the focal length`);
  }
  if (p.ipdMm >= p.screenWidthMm) throw new RangeError(`viewer parameter 'ipdMm' (${p.ipdMm} mm) must be less than 'screenWidthMm' (${p.screenWidthMm} mm)`);
  return p;
}

/**
 * The virtual image of the screen seen through a lens (thin-lens equation 1/d + 1/d′ = 1/f with a
 * virtual image, d′ = d·f / (f − d)) and the field of view it subtends from the eye.
 * @param {ViewerParams} p
 * @returns {{ magnification: number, imageDistanceMm: number, eyeToImageMm: number, fovVerticalDeg: number, fovHorizontalDeg: number }}
 *   magnification M = f/(f − d); image distance d′ from the lens, mm; eye to image d′ + eye relief, mm;
 *   one eye's vertical and horizontal field of view, degrees
 */
export function viewerOptics(p) {
  const f = p.focalLengthMm;
  const d = p.lensScreenMm;
  const magnification = f / (f - d);
  const imageDistanceMm = (d * f) / (f - d);
  const eyeToImageMm = imageDistanceMm + p.eyeReliefMm;
  const e = eyeExtentsMm(p, 1);
  const atanDeg = (/** @type {number} */ x) => (Math.atan((magnification * x) / eyeToImageMm) * 180) / Math.PI;
  return {
    magnification,
    imageDistanceMm,
    eyeToImageMm,
    fovVerticalDeg: atanDeg(e.top) - atanDeg(e.bottom),
    fovHorizontalDeg: atanDeg(e.right) - atanDeg(e.left),
  };
}

/**
 * One eye's half of the screen, mm, relative to its lens axis (x right, y up): the left eye sees
 * the left half, whose lens centre sits ipd/2 left of the screen centre; the right eye mirrors it.
 * @param {ViewerParams} p
 * @param {-1 | 1} eye −1 left, +1 right
 * @returns {{ left: number, right: number, top: number, bottom: number }}
 */
export function eyeExtentsMm(p, eye) {
  const halfW = p.screenWidthMm / 2;
  const halfIpd = p.ipdMm / 2;
  const top = p.screenHeightMm / 2;
  return eye < 0 ? { left: halfIpd - halfW, right: halfIpd, top, bottom: -top } : { left: -halfIpd, right: halfW - halfIpd, top, bottom: -top };
}

/**
 * An eye's off-axis frustum at distance `near` (scene units): the magnified half screen as seen
 * from the eye, for `Matrix4.makePerspective(left, right, top, bottom, near, far)`.
 * @param {ViewerParams} p
 * @param {-1 | 1} eye −1 left, +1 right
 * @param {number} near near-plane distance (any unit; the result is in the same unit)
 * @returns {{ left: number, right: number, top: number, bottom: number }}
 */
export function eyeFrustum(p, eye, near) {
  const { magnification, eyeToImageMm } = viewerOptics(p);
  const s = (near * magnification) / eyeToImageMm;
  const e = eyeExtentsMm(p, eye);
  return { left: e.left * s, right: e.right * s, top: e.top * s, bottom: e.bottom * s };
}

/**
 * The lens centre in the eye's half viewport, texture coordinates (u right, v up, 0..1).
 * @param {ViewerParams} p
 * @param {-1 | 1} eye −1 left, +1 right
 * @returns {[number, number]} [u, v]
 */
export function lensCenterUv(p, eye) {
  const e = eyeExtentsMm(p, eye);
  return [-e.left / (e.right - e.left), 0.5];
}

/**
 * Barrel pre-distortion: the factor by which the pass scales an output point's offset from the
 * lens centre to find its source, 1 + K1·r² + K2·r⁴, with r the offset in units of the lens–screen
 * distance (the convention of the course's shader).
 * @param {number} k1
 * @param {number} k2
 * @param {number} r radius / lens–screen distance
 * @returns {number}
 */
export function distortionFactor(k1, k2, r) {
  const r2 = r * r;
  return 1 + k1 * r2 + k2 * r2 * r2;
}
