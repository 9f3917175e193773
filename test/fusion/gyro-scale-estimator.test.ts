import { describe, it, expect } from 'vitest';
import { DEFAULT_GYRO_SCALE_PARAMS, GyroScaleEstimator, IN_ACC_NORM, IN_BLOCK, IN_COUNT, IN_SX, IN_SY, IN_SZ, IN_TIME } from '../../server/src/fusion/gyro-scale-estimator.js';
import { VqfFilter } from '../../server/src/fusion/vqf-filter.js';
import { quatFromAxisAngle, quatMultiply, type Quat } from '../../server/src/math/quat.js';
import type { Vec3 } from '../../server/src/math/vec3.js';
import { inclinationError, staticReadings } from './synthetic-motion.js';

const DEG = Math.PI / 180;
const DT = 0.01;

/** One sample into the block, as VqfFilter.updateAcc writes it; true when the block's update is due. */
function accumulate(e: GyroScaleEstimator, rate: Readonly<Vec3>, accLpNorm: number): boolean {
  const inp = e.input;
  inp[IN_TIME] += DT;
  inp[IN_COUNT] += 1;
  inp[IN_SX] += rate[0];
  inp[IN_SY] += rate[1];
  inp[IN_SZ] += rate[2];
  inp[IN_ACC_NORM] = accLpNorm;
  return inp[IN_COUNT] >= inp[IN_BLOCK];
}

/**
 * Feeds the estimator a rotation at `rate` rad/s about sensor x, held along earth x (R·e_x = e_x), so
 * the drift a scale error s_x leaves in the tilt correction is `rate`·s_x about earth x: the residual
 * is that plus white `noise` rad/s.
 */
function feedRotationAboutX(e: GyroScaleEstimator, n: number, rate: number, trueScale: number, opts: { noise?: number; accLpNorm?: number; inMotion?: boolean } = {}): void {
  const q: Quat = [1, 0, 0, 0];
  const w: Vec3 = [rate, 0, 0];
  const res: Vec3 = [0, 0, 0];
  let seed = 7;
  const rand = (): number => {
    seed = (seed * 1103515245 + 12345) % 2147483648;
    return seed / 2147483648 - 0.5;
  };
  for (let i = 0; i < n; i++) {
    const h = 0.5 * rate * i * DT;
    q[0] = Math.cos(h);
    q[1] = Math.sin(h);
    // The residual is what remains after the current estimate is applied: rate·(s_true − ŝ).
    res[0] = rate * (trueScale - e.scale[0]) + (opts.noise ?? 0) * rand() * Math.sqrt(12);
    res[1] = (opts.noise ?? 0) * rand() * Math.sqrt(12);
    if (accumulate(e, w, opts.accLpNorm ?? 9.80665)) e.update(q, res, opts.inMotion ?? true);
  }
}

describe('GyroScaleEstimator', () => {
  it('converges to a known scale error of the rotating axis; the unobserved axes stay at 0', () => {
    const e = new GyroScaleEstimator(DEFAULT_GYRO_SCALE_PARAMS, DT);
    const s0 = e.sigma;
    expect(s0).toBeCloseTo(DEFAULT_GYRO_SCALE_PARAMS.sigmaInit, 12);
    feedRotationAboutX(e, 6000, 200 * DEG, 0.01, { noise: 0.2 * DEG });
    expect(e.scale[0]).toBeGreaterThan(0.009);
    expect(e.scale[0]).toBeLessThan(0.011);
    expect(Math.abs(e.scale[1])).toBeLessThan(1e-9);
    expect(Math.abs(e.scale[2])).toBeLessThan(1e-9);
    expect(e.gain[0]).toBeCloseTo(1 / (1 + e.scale[0]), 12);
    // y and z were never observed: their uncertainty is still the initial one.
    expect(e.sigma).toBeCloseTo(s0, 9);
  });

  it('stays put at rest, below the least rate, while accelerating, and outside motion updates', () => {
    for (const opts of [
      { rate: 0, o: {} },
      { rate: 0.8 * DEFAULT_GYRO_SCALE_PARAMS.minRate, o: {} },
      { rate: 200 * DEG, o: { accLpNorm: 9.80665 + 2 * DEFAULT_GYRO_SCALE_PARAMS.maxAccDev } },
      { rate: 200 * DEG, o: { inMotion: false } },
    ]) {
      const e = new GyroScaleEstimator(DEFAULT_GYRO_SCALE_PARAMS, DT);
      feedRotationAboutX(e, 3000, opts.rate, 0.02, opts.o);
      expect(e.scale).toEqual([0, 0, 0]);
    }
  });

  it('on zero-mean noise alone the estimate stays well inside its uncertainty', () => {
    const e = new GyroScaleEstimator(DEFAULT_GYRO_SCALE_PARAMS, DT);
    feedRotationAboutX(e, 6000, 200 * DEG, 0, { noise: 2 * DEG });
    expect(Math.abs(e.scale[0])).toBeLessThan(0.001);
  });

  it('clips the estimate to ±clip', () => {
    const e = new GyroScaleEstimator({ ...DEFAULT_GYRO_SCALE_PARAMS, clip: 0.005 }, DT);
    feedRotationAboutX(e, 6000, 200 * DEG, 0.02);
    expect(e.scale[0]).toBeCloseTo(0.005, 12);
    feedRotationAboutX(e, 6000, 200 * DEG, -0.02);
    expect(e.scale[0]).toBeCloseTo(-0.005, 12);
  });

  it('round-trips its state through JSON and rejects a malformed one unchanged', () => {
    const a = new GyroScaleEstimator(DEFAULT_GYRO_SCALE_PARAMS, DT);
    feedRotationAboutX(a, 1500, 150 * DEG, 0.01, { noise: 0.5 * DEG });
    const b = new GyroScaleEstimator(DEFAULT_GYRO_SCALE_PARAMS, DT);
    b.setState(JSON.parse(JSON.stringify(a.getState())));
    feedRotationAboutX(a, 500, 150 * DEG, 0.01);
    feedRotationAboutX(b, 500, 150 * DEG, 0.01);
    expect(b.getState()).toEqual(a.getState());
    const before = JSON.stringify(b.getState());
    expect(() => b.setState({ ...b.getState(), scale: [0, NaN, 0] })).toThrow(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION' }));
    expect(JSON.stringify(b.getState())).toBe(before);
  });

  it('never produces NaN from non-finite or huge inputs', () => {
    const e = new GyroScaleEstimator(DEFAULT_GYRO_SCALE_PARAMS, DT);
    const q: Quat = [1, 0, 0, 0];
    for (const v of [NaN, Infinity, -Infinity, 1e300]) {
      for (let i = 0; i < 10; i++) if (accumulate(e, [v, v, 0], 9.80665)) e.update(q, [v, -v, 0], true);
    }
    feedRotationAboutX(e, 100, 200 * DEG, 0.01);
    for (const s of [...e.scale, ...e.gain, e.sigma]) expect(Number.isFinite(s)).toBe(true);
  });
});

describe('VqfFilter gyroScaleEstEnabled', () => {
  /**
   * Turns about an axis 45° off vertical, back and forth (150 °/s peak, 20 s period: more than a
   * turn each way; a steady rate would make the scale error a constant bias, which the bias
   * estimate takes), the gyro reading (1 + 1 %) of the rate, exact accelerometer: the scale of the
   * turning axes is learnt and the tilt error falls.
   */
  it('learns a 1 % gyro scale error from the tilt correction and cuts the inclination error', () => {
    const axis: Vec3 = [Math.SQRT1_2, 0, Math.SQRT1_2];
    const q0 = quatFromAxisAngle([1, 0, 0], 0.3);
    const r0 = 150 * DEG, wm = (2 * Math.PI) / 20;
    const run = (on: boolean): { scale: Vec3; incl: number } => {
      const f = new VqfFilter({ gyroScaleEstEnabled: on });
      const gyr: Vec3 = [0, 0, 0];
      const est: Quat = [1, 0, 0, 0];
      let sum = 0;
      const n = 9000, tail = 2000;
      for (let i = 0; i < n; i++) {
        const t = i * DT;
        const rate = r0 * Math.sin(wm * t);
        const angle = (r0 / wm) * (1 - Math.cos(wm * t));
        for (let c = 0; c < 3; c++) gyr[c] = axis[c] * rate * 1.01;
        const truth = quatMultiply(q0, quatFromAxisAngle(axis, angle));
        f.update(gyr, staticReadings(truth).acc, null, DT);
        if (i >= n - tail) sum += inclinationError(f.getQuat(est), truth) / tail;
      }
      return { scale: f.getGyroScale(), incl: sum };
    };
    const off = run(false), on = run(true);
    expect(off.scale).toEqual([0, 0, 0]);
    // Slow by design: after 90 s about 0.4 % each, on its way to 1 %; the unobserved y axis stays near 0.
    for (const c of [0, 2]) {
      expect(on.scale[c]).toBeGreaterThan(0.0025);
      expect(on.scale[c]).toBeLessThan(0.012);
    }
    expect(Math.abs(on.scale[1])).toBeLessThan(1e-4);
    expect(on.incl).toBeLessThan(0.75 * off.incl);
  });
});
