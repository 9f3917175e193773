/**
 * Gyro bias estimation as in VQF: a 3-state Kalman filter on the bias b (rad/s, sensor frame).
 * At rest the measurement is the low-passed gyro itself. In motion, the inclination correction
 * the accelerometer demands is read as the drift a wrong bias would cause: with R the low-passed
 * sensor-to-earth rotation matrix, the horizontal correction rate measures (R·b)_xy; the vertical
 * component gets a weak pull to its current value so it neither drifts nor jumps.
 */
import type { Quat } from '../math/quat.js';
import type { Vec3 } from '../math/vec3.js';
import { ButterworthLowpass, type ButterworthLowpassState } from './butterworth-lowpass.js';
import { ImuError } from '../errors.js';
import { doubleArray, doubleZeros } from './double-elements.js';

/** Settings in SI units. */
export interface GyroBiasConfig {
  /** Whether to estimate during motion. */
  motion: boolean;
  /** Whether to estimate at rest. */
  rest: boolean;
  /** Low-pass time constant matching the accelerometer's, s. */
  tauAcc: number;
  /** Initial standard deviation, rad/s. */
  sigmaInit: number;
  /** Time in which the uncertainty grows from 0 to 0.1 °/s, s. */
  forgettingTime: number;
  /** Bias and innovation clip per axis, rad/s. */
  clip: number;
  /** Steady-state standard deviation in motion, rad/s. */
  sigmaMotion: number;
  /** Vertical measurement weight relative to the horizontal ones (smaller = weaker). */
  verticalForgettingFactor: number;
  /** Steady-state standard deviation at rest, rad/s. */
  sigmaRest: number;
}

/** JSON state of a {@link GyroBiasEstimator}. */
export interface GyroBiasState {
  bias: number[];
  p: number[];
  rFilter: ButterworthLowpassState;
  biasFilter: ButterworthLowpassState;
}

// Covariances are kept in (0.01 °/s)² so that their magnitudes stay near 1.
const P_SCALE = (180 / Math.PI) * 100;

export class GyroBiasEstimator {
  /** Current bias estimate, rad/s, sensor frame. */
  readonly bias: Vec3 = doubleArray(0, 0, 0);
  /**
   * What the last in-motion update left of the horizontal drift-rate measurement (earth x, y; z 0),
   * rad/s: the innovation less what the bias step explained. Read by the gyro scale estimate.
   */
  readonly residual: Vec3 = doubleArray(0, 0, 0);
  /** Whether the last {@link update} was an in-motion update ({@link residual} is its). */
  inMotion = false;
  private readonly p = doubleZeros(9);
  private readonly rFilter: ButterworthLowpass;
  private readonly biasFilter: ButterworthLowpass;
  private p0 = 0;
  private v = 0;
  private wMotion = 0;
  private wVertical = 0;
  private wRest = 0;
  private invDt = 0;
  // The settings update reads, as own fields of one representation each (double, boolean): read
  // through a copied cfg object, whose shape follows the values given (a Smi here, a double there),
  // update saw several maps once a 6D and a 9D filter ran in one process, and boxed numbers.
  private clip = 0.1;
  private motion = true;
  private atRest = true;
  // scratch: plain arrays like the other inputs of the shared ButterworthLowpass.step, so its element
  // accesses see one kind (a Float64Array here made them polymorphic for every filter)
  private readonly r: number[] = [0.5, 0, 0, 0, 0.5, 0, 0, 0, 0.5];
  private readonly rb: number[] = [0.5, 0.5];

  /** `dt`: accelerometer sample period, s. */
  constructor(cfg: GyroBiasConfig, dt: number) {
    this.rFilter = new ButterworthLowpass(9, cfg.tauAcc, dt);
    this.biasFilter = new ButterworthLowpass(2, cfg.tauAcc, dt);
    this.configure(cfg, dt);
    this.resetCovariance();
  }

  /** New settings and/or sample period `dt` s. */
  configure(cfg: GyroBiasConfig, dt: number): void {
    this.clip = +cfg.clip;
    this.motion = cfg.motion;
    this.atRest = cfg.rest;
    this.invDt = 1 / dt;
    this.rFilter.configure(cfg.tauAcc, dt);
    this.biasFilter.configure(cfg.tauAcc, dt);
    const sq = (x: number): number => x * x;
    this.p0 = sq(cfg.sigmaInit * P_SCALE);
    this.v = (sq(0.1 * 100) * dt) / cfg.forgettingTime;
    // W chosen so that the steady-state P of the random walk with noise v equals σ².
    const pm = sq(cfg.sigmaMotion * P_SCALE);
    this.wMotion = (pm * pm) / this.v + pm;
    this.wVertical = this.wMotion / Math.max(cfg.verticalForgettingFactor, 1e-10);
    const pr = sq(cfg.sigmaRest * P_SCALE);
    this.wRest = (pr * pr) / this.v + pr;
  }

  /** Standard deviation of the estimate, rad/s (largest diagonal element). */
  get sigma(): number {
    const p = this.p;
    const m = p[0] > p[4] ? p[0] : p[4];
    return Math.sqrt(m > p[8] ? m : p[8]) / P_SCALE;
  }

  /**
   * One step per accelerometer sample. `q6`: current 6D orientation; `accEarth`: the normalised
   * low-passed accelerometer in the 6D earth frame before this step's correction; `rest` and
   * `gyrLp` (rad/s) from the rest detector.
   */
  update(q6: Readonly<Quat>, accEarth: Readonly<Vec3>, rest: boolean, gyrLp: Readonly<Vec3>): void {
    this.inMotion = false;
    if (this.motion === false && this.atRest === false) return;
    const b = this.bias;
    const r = this.r;
    quatToMatrix(q6, r);
    this.rb[0] = r[0] * b[0] + r[1] * b[1] + r[2] * b[2];
    this.rb[1] = r[3] * b[0] + r[4] * b[1] + r[5] * b[2];
    this.rFilter.step9(r, r);
    this.biasFilter.step2(this.rb, this.rb);

    const p = this.p;
    // Prediction: the bias may wander; the uncertainty grows but never beyond its initial value.
    if (p[0] < this.p0) p[0] += this.v;
    if (p[4] < this.p0) p[4] += this.v;
    if (p[8] < this.p0) p[8] += this.v;

    // Measurement y = H b with innovation e and noise diag(w0, w1, w2).
    let h0 = 1, h1 = 0, h2 = 0, h3 = 0, h4 = 1, h5 = 0, h6 = 0, h7 = 0, h8 = 1;
    let e0: number, e1: number, e2: number, w0: number, w1: number, w2: number;
    let inMotion = false;
    const b0 = b[0], b1 = b[1], b2 = b[2];
    if (rest === true && this.atRest === true) {
      e0 = gyrLp[0] - b0;
      e1 = gyrLp[1] - b1;
      e2 = gyrLp[2] - b2;
      w0 = w1 = w2 = this.wRest;
    } else if (this.motion === true) {
      h0 = r[0]; h1 = r[1]; h2 = r[2]; h3 = r[3]; h4 = r[4]; h5 = r[5]; h6 = r[6]; h7 = r[7]; h8 = r[8];
      const inv = this.invDt;
      e0 = -accEarth[1] * inv + this.rb[0] - (h0 * b0 + h1 * b1 + h2 * b2);
      e1 = accEarth[0] * inv + this.rb[1] - (h3 * b0 + h4 * b1 + h5 * b2);
      e2 = -(h6 * b0 + h7 * b1 + h8 * b2);
      w0 = w1 = this.wMotion;
      w2 = this.wVertical;
      inMotion = true;
    } else {
      return;
    }
    const clip = this.clip;
    e0 = e0 > clip ? clip : e0 < -clip ? -clip : e0;
    e1 = e1 > clip ? clip : e1 < -clip ? -clip : e1;
    e2 = e2 > clip ? clip : e2 < -clip ? -clip : e2;

    // Columns c_j = P h_jᵀ of P Hᵀ (h_j = row j of H).
    const p00 = p[0], p01 = p[1], p02 = p[2], p11 = p[4], p12 = p[5], p22 = p[8];
    const c00 = p00 * h0 + p01 * h1 + p02 * h2, c01 = p01 * h0 + p11 * h1 + p12 * h2, c02 = p02 * h0 + p12 * h1 + p22 * h2;
    const c10 = p00 * h3 + p01 * h4 + p02 * h5, c11 = p01 * h3 + p11 * h4 + p12 * h5, c12 = p02 * h3 + p12 * h4 + p22 * h5;
    const c20 = p00 * h6 + p01 * h7 + p02 * h8, c21 = p01 * h6 + p11 * h7 + p12 * h8, c22 = p02 * h6 + p12 * h7 + p22 * h8;
    // S = H P Hᵀ + W (symmetric) and its inverse.
    const s00 = h0 * c00 + h1 * c01 + h2 * c02 + w0;
    const s01 = h0 * c10 + h1 * c11 + h2 * c12;
    const s02 = h0 * c20 + h1 * c21 + h2 * c22;
    const s11 = h3 * c10 + h4 * c11 + h5 * c12 + w1;
    const s12 = h3 * c20 + h4 * c21 + h5 * c22;
    const s22 = h6 * c20 + h7 * c21 + h8 * c22 + w2;
    const a00 = s11 * s22 - s12 * s12, a01 = s02 * s12 - s01 * s22, a02 = s01 * s12 - s02 * s11;
    const det = s00 * a00 + s01 * a01 + s02 * a02;
    if (!(det > 0 && det < Infinity)) return; // positive and finite, as one comparison (Number.isFinite here boxed det)
    const id = 1 / det;
    const i00 = a00 * id, i01 = a01 * id, i02 = a02 * id;
    const i11 = (s00 * s22 - s02 * s02) * id, i12 = (s01 * s02 - s00 * s12) * id, i22 = (s00 * s11 - s01 * s01) * id;
    // K = [c0 c1 c2] S⁻¹: b += K e = Σ_j c_j (S⁻¹ e)_j; P −= Σ_ij c_i S⁻¹_ij c_jᵀ.
    const u0 = i00 * e0 + i01 * e1 + i02 * e2, u1 = i01 * e0 + i11 * e1 + i12 * e2, u2 = i02 * e0 + i12 * e1 + i22 * e2;
    // Bias and covariance are stored as soon as each is known, so fewer values stay live at once
    // (with all of them live, TurboFan spills them to the stack and reloads them).
    const nb0 = b0 + c00 * u0 + c10 * u1 + c20 * u2;
    const nb1 = b1 + c01 * u0 + c11 * u1 + c21 * u2;
    const nb2 = b2 + c02 * u0 + c12 * u1 + c22 * u2;
    const cb0 = nb0 > clip ? clip : nb0 < -clip ? -clip : nb0;
    const cb1 = nb1 > clip ? clip : nb1 < -clip ? -clip : nb1;
    const cb2 = nb2 > clip ? clip : nb2 < -clip ? -clip : nb2;
    b[0] = cb0;
    b[1] = cb1;
    b[2] = cb2;
    // Written on every update (rest: H = I, unused), straight-line: 6 products, no branch first taken late.
    const db0 = cb0 - b0, db1 = cb1 - b1, db2 = cb2 - b2;
    this.residual[0] = e0 - (h0 * db0 + h1 * db1 + h2 * db2);
    this.residual[1] = e1 - (h3 * db0 + h4 * db1 + h5 * db2);
    this.inMotion = inMotion;
    // d_j = Σ_i S⁻¹_ji c_i, then P −= Σ_j d_j c_jᵀ, one d_j at a time.
    const d00 = i00 * c00 + i01 * c10 + i02 * c20, d10 = i01 * c00 + i11 * c10 + i12 * c20, d20 = i02 * c00 + i12 * c10 + i22 * c20;
    const q00 = p00 - (d00 * c00 + d10 * c10 + d20 * c20);
    const q01 = p01 - (d00 * c01 + d10 * c11 + d20 * c21);
    const q02 = p02 - (d00 * c02 + d10 * c12 + d20 * c22);
    p[0] = q00; p[1] = q01; p[2] = q02; p[3] = q01; p[6] = q02;
    const d01 = i00 * c01 + i01 * c11 + i02 * c21, d11 = i01 * c01 + i11 * c11 + i12 * c21, d21 = i02 * c01 + i12 * c11 + i22 * c21;
    const q11 = p11 - (d01 * c01 + d11 * c11 + d21 * c21);
    const q12 = p12 - (d01 * c02 + d11 * c12 + d21 * c22);
    p[4] = q11; p[5] = q12; p[7] = q12;
    const d02 = i00 * c02 + i01 * c12 + i02 * c22, d12 = i01 * c02 + i11 * c12 + i12 * c22, d22 = i02 * c02 + i12 * c12 + i22 * c22;
    p[8] = p22 - (d02 * c02 + d12 * c12 + d22 * c22);
  }

  private resetCovariance(): void {
    this.p.fill(0);
    this.p[0] = this.p[4] = this.p[8] = this.p0;
  }

  reset(): void {
    this.bias.fill(0);
    this.resetCovariance();
    this.rFilter.reset();
    this.biasFilter.reset();
  }

  getState(): GyroBiasState {
    return { bias: [...this.bias], p: Array.from(this.p), rFilter: this.rFilter.getState(), biasFilter: this.biasFilter.getState() };
  }

  setState(s: GyroBiasState): void {
    if (!s || !Array.isArray(s.bias) || s.bias.length !== 3 || !Array.isArray(s.p) || s.p.length !== 9) {
      throw new ImuError('IMU_ERR_BAD_OPTION', "option 'state': gyro bias state is malformed", { option: 'state' });
    }
    this.rFilter.setState(s.rFilter);
    this.biasFilter.setState(s.biasFilter);
    for (let i = 0; i < 3; i++) this.bias[i] = Number(s.bias[i]);
    for (let i = 0; i < 9; i++) this.p[i] = Number(s.p[i]);
  }
}

/** Row-major rotation matrix of unit `q` (sensor to earth). */
function quatToMatrix(q: Readonly<Quat>, m: number[]): void {
  const w = q[0], x = q[1], y = q[2], z = q[3];
  m[0] = 1 - 2 * (y * y + z * z);
  m[1] = 2 * (x * y - w * z);
  m[2] = 2 * (x * z + w * y);
  m[3] = 2 * (x * y + w * z);
  m[4] = 1 - 2 * (x * x + z * z);
  m[5] = 2 * (y * z - w * x);
  m[6] = 2 * (x * z - w * y);
  m[7] = 2 * (y * z + w * x);
  m[8] = 1 - 2 * (x * x + y * y);
}
