/** Types for viewer-optics.js (plain JS served to the page; this lets the Node tests type-check). */
export interface ViewerParams {
  k1: number;
  k2: number;
  focalLengthMm: number;
  lensScreenMm: number;
  eyeReliefMm: number;
  screenWidthMm: number;
  screenHeightMm: number;
  ipdMm: number;
}
export const DEFAULT_VIEWER_PARAMS: Readonly<ViewerParams>;
export const VIEWER_PARAM_RANGES: Readonly<Record<keyof ViewerParams, Readonly<{ min: number; max: number; step: number; unit: string }>>>;
export function checkViewerParams(p: ViewerParams): ViewerParams;
export function viewerOptics(p: ViewerParams): { magnification: number; imageDistanceMm: number; eyeToImageMm: number; fovVerticalDeg: number; fovHorizontalDeg: number };
export function eyeExtentsMm(p: ViewerParams, eye: -1 | 1): { left: number; right: number; top: number; bottom: number };
export function eyeFrustum(p: ViewerParams, eye: -1 | 1, near: number): { left: number; right: number; top: number; bottom: number };
export function lensCenterUv(p: ViewerParams, eye: -1 | 1): [number, number];
export function distortionFactor(k1: number, k2: number, r: number): number;
