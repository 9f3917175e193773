/** Types for pose-predict.js (plain JS served to the page; this lets the Node tests type-check). */
export function predictThree(q: ArrayLike<number>, rate: ArrayLike<number> | null | undefined, horizonS: number): number[];
