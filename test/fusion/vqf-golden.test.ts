// Golden test against the authors' reference VQF (PyPI `vqf`, C++ core): with REFERENCE_VQF_PARAMS
// our filter gives the same orientation at every sample of three bundled-trial segments. The
// fixture is made by `python3 scripts/vqf_reference.py golden` (CI needs no Python).
import { describe, it, expect } from 'vitest';
import { readFileSync } from 'node:fs';
import { gunzipSync } from 'node:zlib';
import { join } from 'node:path';
import { VqfFilter, REFERENCE_VQF_PARAMS } from '../../server/src/fusion/vqf-filter.js';
import { readTrial } from '../../server/src/dataset/trial-reader.js';
import type { Quat } from '../../server/src/math/quat.js';
import type { Vec3 } from '../../server/src/math/vec3.js';

interface Segment {
  trial: string;
  first: number;
  samples: number;
  dt: number;
  quat6D: string;
  delta: string;
  restRuns: number[];
  magDistRuns: number[];
  finalBias: number[];
}
const fixture = JSON.parse(readFileSync(join(__dirname, '../fixtures/vqf-golden.json'), 'utf8')) as { quantum: number; segments: Segment[] };

/** Inverse of scripts/vqf_reference.py encode_series: n×k values from second differences in zigzag varints. */
function decodeSeries(b64: string, k: number, quantum: number): Float64Array {
  const bytes = gunzipSync(Buffer.from(b64, 'base64'));
  const d: number[] = [];
  let v = 0, shift = 0;
  for (const b of bytes) {
    v += (b & 0x7f) * 2 ** shift;
    shift += 7;
    if (b < 0x80) {
      d.push(v % 2 === 0 ? v / 2 : -(v + 1) / 2);
      v = 0;
      shift = 0;
    }
  }
  const n = d.length / k;
  const out = new Float64Array(d.length);
  for (let c = 0; c < k; c++) {
    let first = 0, value = 0;
    for (let i = 0; i < n; i++) {
      first += d[i * k + c];
      value += first;
      out[i * k + c] = value * quantum;
    }
  }
  return out;
}

/** Flags from run lengths (first run is false). */
function fromRuns(runs: number[]): boolean[] {
  const out: boolean[] = [];
  runs.forEach((len, i) => { for (let j = 0; j < len; j++) out.push(i % 2 === 1); });
  return out;
}

/** Angle between unit quaternions, degrees (sign-invariant). */
function angleDeg(a: Readonly<Quat>, b: Readonly<Quat>): number {
  // 2·atan2(|vector part|, |scalar part|) of a* ⊗ b: accurate for tiny angles, where 2·acos(dot) is not.
  const dot = Math.abs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]);
  const sx = a[0] * b[1] - a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  const sy = a[0] * b[2] - a[2] * b[0] + a[3] * b[1] - a[1] * b[3];
  const sz = a[0] * b[3] - a[3] * b[0] + a[1] * b[2] - a[2] * b[1];
  return (2 * Math.atan2(Math.hypot(sx, sy, sz), dot) * 180) / Math.PI;
}

describe('VqfFilter with REFERENCE_VQF_PARAMS equals the reference VQF sample by sample', () => {
  for (const seg of fixture.segments) {
    it(`${seg.trial}, ${seg.samples} samples from row ${seg.first}: 6D and 9D within 1e-6°, same rest and disturbance flags`, () => {
      const tr = readTrial(join(__dirname, '../../data/broad', `${seg.trial}.csv.gz`));
      const q6 = decodeSeries(seg.quat6D, 4, fixture.quantum);
      const delta = decodeSeries(seg.delta, 1, fixture.quantum);
      const rest = fromRuns(seg.restRuns);
      const magDist = fromRuns(seg.magDistRuns);
      expect(q6.length).toBe(4 * seg.samples);
      expect(rest.length).toBe(seg.samples);
      const f = new VqfFilter(REFERENCE_VQF_PARAMS);
      const g: Vec3 = [0, 0, 0], a: Vec3 = [0, 0, 0], m: Vec3 = [0, 0, 0];
      const est: Quat = [1, 0, 0, 0], ref: Quat = [1, 0, 0, 0], ref9: Quat = [1, 0, 0, 0];
      let worst6 = 0, worst9 = 0, flagMismatches = 0;
      for (let i = 0; i < seg.samples; i++) {
        const k = 3 * (seg.first + i);
        for (let c = 0; c < 3; c++) {
          g[c] = tr.gyr[k + c];
          a[c] = tr.acc[k + c];
          m[c] = tr.mag[k + c];
        }
        f.update(g, a, m, seg.dt);
        for (let c = 0; c < 4; c++) ref[c] = q6[4 * i + c];
        worst6 = Math.max(worst6, angleDeg(f.getQuat6D(est), ref));
        // Reference 9D = Rz(δ) ⊗ q6D.
        const ch = Math.cos(delta[i] / 2), sh = Math.sin(delta[i] / 2);
        ref9[0] = ch * ref[0] - sh * ref[3];
        ref9[1] = ch * ref[1] - sh * ref[2];
        ref9[2] = ch * ref[2] + sh * ref[1];
        ref9[3] = ch * ref[3] + sh * ref[0];
        worst9 = Math.max(worst9, angleDeg(f.getQuat(est), ref9));
        const flags = f.getFlags();
        if (flags.rest !== rest[i] || flags.magDisturbed !== magDist[i]) flagMismatches++;
      }
      expect(worst6).toBeLessThan(1e-6);
      expect(worst9).toBeLessThan(1e-6);
      expect(flagMismatches).toBe(0);
      const bias = f.getFlags().bias ?? [NaN, NaN, NaN];
      for (let c = 0; c < 3; c++) expect(Math.abs(bias[c] - seg.finalBias[c])).toBeLessThan(1e-10);
      // The segment exercises what it is meant to: rest, disturbed and undisturbed field.
      expect(rest.some((r) => r)).toBe(true);
      expect(magDist.some((d) => d)).toBe(true);
    });
  }

  it('the fixture covers an accepted (undisturbed) field', () => {
    expect(fixture.segments.some((s) => fromRuns(s.magDistRuns).some((d) => !d))).toBe(true);
  });

  it('the default parameters do deviate (the test would notice a silent change to the reference set)', () => {
    const seg = fixture.segments[0];
    const tr = readTrial(join(__dirname, '../../data/broad', `${seg.trial}.csv.gz`));
    const q6 = decodeSeries(seg.quat6D, 4, fixture.quantum);
    const f = new VqfFilter();
    const g: Vec3 = [0, 0, 0], a: Vec3 = [0, 0, 0], m: Vec3 = [0, 0, 0];
    const est: Quat = [1, 0, 0, 0], ref: Quat = [1, 0, 0, 0];
    let worst = 0;
    for (let i = 0; i < seg.samples; i++) {
      const k = 3 * (seg.first + i);
      for (let c = 0; c < 3; c++) { g[c] = tr.gyr[k + c]; a[c] = tr.acc[k + c]; m[c] = tr.mag[k + c]; }
      f.update(g, a, m, seg.dt);
      for (let c = 0; c < 4; c++) ref[c] = q6[4 * i + c];
      worst = Math.max(worst, angleDeg(f.getQuat6D(est), ref));
    }
    expect(worst).toBeGreaterThan(1e-4);
  });
});
