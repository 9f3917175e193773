/**
 * The sphere of directions cut into 100 regions of equal area, as MotionCal does for its "gaps"
 * figure: latitude bands of 1, 15, 34, 34, 15 and 1 regions (north to south), each band cut into
 * equal longitude steps. Equal area on a sphere means equal steps in z (Archimedes), so each band's
 * z boundaries follow from the counts alone: z = 1 − 2·(regions above)/100.
 */

/** Regions per latitude band, north (z = +1) to south. The one definition; the page derives the boundaries from it. */
export const SPHERE_BANDS: readonly number[] = Object.freeze([1, 15, 34, 34, 15, 1]);

/** Number of regions. */
export const SPHERE_REGIONS = SPHERE_BANDS.reduce((s, n) => s + n, 0);

/** For each band: its upper z, lower z and the index of its first region. */
const BAND_LAYOUT = (() => {
  const out: { zTop: number; zBottom: number; first: number; count: number }[] = [];
  let above = 0;
  for (const count of SPHERE_BANDS) {
    out.push({ zTop: 1 - (2 * above) / SPHERE_REGIONS, zBottom: 1 - (2 * (above + count)) / SPHERE_REGIONS, first: above, count });
    above += count;
  }
  return out;
})();

/** Region 0..99 of the direction (x, y, z) (any length > 0); longitude 0 is +x, counted counter-clockwise about +z. */
export function sphereRegion(x: number, y: number, z: number): number {
  const r = Math.sqrt(x * x + y * y + z * z);
  const zn = r > 0 ? z / r : 1;
  let b = 0;
  while (b < BAND_LAYOUT.length - 1 && zn < BAND_LAYOUT[b].zBottom) b++;
  const band = BAND_LAYOUT[b];
  if (band.count === 1) return band.first;
  let lon = Math.atan2(y, x);
  if (lon < 0) lon += 2 * Math.PI;
  return band.first + Math.min(band.count - 1, Math.floor((lon / (2 * Math.PI)) * band.count));
}

/** Unit vector at the middle of region `k`: mid-latitude of its band, mid-longitude of its step (the poles for the caps). */
export function regionCentre(k: number): [number, number, number] {
  const band = BAND_LAYOUT.find((b) => k >= b.first && k < b.first + b.count);
  if (band === undefined) throw new RangeError(`sphere region ${k} is not 0..${SPHERE_REGIONS - 1}`);
  if (band.count === 1) return [0, 0, band.zTop > 0 ? 1 : -1];
  const lat = (Math.asin(band.zTop) + Math.asin(band.zBottom)) / 2;
  const lon = ((k - band.first + 0.5) / band.count) * 2 * Math.PI;
  return [Math.cos(lat) * Math.cos(lon), Math.cos(lat) * Math.sin(lon), Math.sin(lat)];
}
