/**
 * Magnetometer hard/soft-iron calibration: least-squares fit of a general ellipsoid
 * (x−o)ᵀQ(x−o) = 1 to raw field samples, then the symmetric soft-iron matrix W = R·√Q that maps
 * (raw − o) onto a sphere of radius R, with R chosen so that det W = 1 (volume kept).
 */
import { ImuError } from '../errors.js';
import type { Vec3 } from '../math/vec3.js';
import { det3, solveLinearSystem, symmetricEigen, symmetricMatrixFunction } from '../math/linear-algebra.js';

/** Result of {@link fitEllipsoid}. */
export interface EllipsoidFit {
  /** Hard-iron offset, µT (sensor frame). */
  offset: Vec3;
  /** Symmetric 3×3 soft-iron matrix (det 1): calibrated = softIron·(raw − offset). */
  softIron: number[][];
  /** Radius of the calibrated sphere, µT (the local field strength). */
  fieldStrength: number;
  /** RMS of |calibrated| − fieldStrength over the points, µT. */
  residualRms: number;
  /** Ratio of the ellipsoid's longest to shortest axis (1 = no soft iron), unitless. */
  axisRatio: number;
}

/** Fewer points cannot constrain 9 parameters against noise. */
export const MIN_ELLIPSOID_POINTS = 30;

/**
 * Fits an ellipsoid to `points` (x, y, z per point, µT); throws `IMU_ERR_CALIBRATION` when too few
 * or degenerate. Whether the fit is plausible (coverage, field, axis ratio) is mag-fit-quality.ts's call.
 */
export function fitEllipsoid(points: Float64Array): EllipsoidFit {
  const n = Math.floor(points.length / 3);
  if (points.length % 3 !== 0 || n < MIN_ELLIPSOID_POINTS) {
    throw new ImuError('IMU_ERR_CALIBRATION', `ellipsoid fit needs at least ${MIN_ELLIPSOID_POINTS} points (x, y, z each), got ${points.length / 3}`, { points: points.length / 3 });
  }
  for (let i = 0; i < points.length; i++) {
    if (!Number.isFinite(points[i])) throw new ImuError('IMU_ERR_CALIBRATION', `ellipsoid fit: point ${Math.floor(i / 3)} is not finite`);
  }
  // Centre and scale first so the normal equations stay well conditioned (µT² vs µT vs 1).
  let mx = 0, my = 0, mz = 0;
  for (let i = 0; i < n; i++) {
    mx += points[3 * i];
    my += points[3 * i + 1];
    mz += points[3 * i + 2];
  }
  mx /= n;
  my /= n;
  mz /= n;
  let ss = 0;
  for (let i = 0; i < n; i++) {
    ss += (points[3 * i] - mx) ** 2 + (points[3 * i + 1] - my) ** 2 + (points[3 * i + 2] - mz) ** 2;
  }
  const scale = Math.sqrt(ss / n);
  if (!(scale > 0)) throw degenerate('all points are the same');
  // Rows [x², y², z², 2xy, 2xz, 2yz, 2x, 2y, 2z] · θ = 1; accumulate AᵀA and Aᵀ1.
  const ata = Array.from({ length: 9 }, () => new Array<number>(9).fill(0));
  const atb = new Array<number>(9).fill(0);
  const row = new Array<number>(9);
  for (let i = 0; i < n; i++) {
    const x = (points[3 * i] - mx) / scale, y = (points[3 * i + 1] - my) / scale, z = (points[3 * i + 2] - mz) / scale;
    row[0] = x * x; row[1] = y * y; row[2] = z * z;
    row[3] = 2 * x * y; row[4] = 2 * x * z; row[5] = 2 * y * z;
    row[6] = 2 * x; row[7] = 2 * y; row[8] = 2 * z;
    for (let r = 0; r < 9; r++) {
      atb[r] += row[r];
      for (let c = r; c < 9; c++) ata[r][c] += row[r] * row[c];
    }
  }
  for (let r = 0; r < 9; r++) for (let c = 0; c < r; c++) ata[r][c] = ata[c][r];
  const theta = solveLinearSystem(ata, atb);
  if (theta === null) throw degenerate('the points do not span three dimensions (a plane or a line)');
  const m = [
    [theta[0], theta[3], theta[4]],
    [theta[3], theta[1], theta[5]],
    [theta[4], theta[5], theta[2]],
  ];
  const g = [theta[6], theta[7], theta[8]];
  const c = solveLinearSystem(m, g.map((v) => -v));
  if (c === null) throw degenerate('the fitted quadric has no centre');
  // (x−c)ᵀM(x−c) = 1 + cᵀMc
  let k = 1;
  for (let i = 0; i < 3; i++) for (let j = 0; j < 3; j++) k += c[i] * m[i][j] * c[j];
  const q = m.map((r) => r.map((v) => v / (k * scale * scale)));
  const { values } = symmetricEigen(q);
  if (!(values[0] > 0) || !Number.isFinite(values[2])) throw degenerate('the fitted quadric is not an ellipsoid');
  const offset: Vec3 = [mx + scale * c[0], my + scale * c[1], mz + scale * c[2]];
  const radius = det3(q) ** (-1 / 6);
  const softIron = symmetricMatrixFunction(q, (l) => radius * Math.sqrt(l));
  let se = 0;
  for (let i = 0; i < n; i++) {
    const x = points[3 * i] - offset[0], y = points[3 * i + 1] - offset[1], z = points[3 * i + 2] - offset[2];
    const cx = softIron[0][0] * x + softIron[0][1] * y + softIron[0][2] * z;
    const cy = softIron[1][0] * x + softIron[1][1] * y + softIron[1][2] * z;
    const cz = softIron[2][0] * x + softIron[2][1] * y + softIron[2][2] * z;
    se += (Math.sqrt(cx * cx + cy * cy + cz * cz) - radius) ** 2;
  }
  return { offset, softIron, fieldStrength: radius, residualRms: Math.sqrt(se / n), axisRatio: Math.sqrt(values[2] / values[0]) };
}

function degenerate(why: string): ImuError {
  return new ImuError('IMU_ERR_CALIBRATION', `ellipsoid fit: degenerate coverage, ${why}; turn the device through all orientations`);
}
