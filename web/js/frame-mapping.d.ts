/** Types for frame-mapping.js (plain JS served to the page; this lets the Node tests type-check). */
export function enuQuatToThree(q: ArrayLike<number>, out?: number[]): number[];
export function enuVecToThree(v: ArrayLike<number>): number[];
export function sensorVecToModel(v: ArrayLike<number>): number[];
export function recenterYawOffset(qThree: ArrayLike<number>, toViewer: ArrayLike<number>): number[];
export function eulerZyxDeg(q: ArrayLike<number>): { yaw: number; pitch: number; roll: number };
export const MODEL_AXES: Readonly<{
  nose: readonly number[];
  leftEar: readonly number[];
  top: readonly number[];
}>;
