import { describe, it, expect } from 'vitest';
import { quatAngleBetween, quatConjugate, quatMultiply, quatNormalize, quatRotate, type Quat } from '../../server/src/math/quat.js';
import { cFixed, type CourseFirmwareCore, OrientationFirmware, PoseFirmware, still, yawSwing, FLAT_ON_DESK } from './course-firmware.js';

const DEG = Math.PI / 180;
const NUM3 = /^-?\d+\.\d{3}$/;
const NUM5 = /^-?\d+\.\d{5}$/;

/** Lines printed over `seconds` of simulated time (in 10 ms steps), with their times. */
function run(fw: CourseFirmwareCore, seconds: number): { t: number; line: string }[] {
  const out: { t: number; line: string }[] = [];
  for (let i = 0; i < Math.round(seconds * 100); i++) for (const l of fw.advanceTimed(10_000)) out.push({ t: l.tUs / 1e6, line: l.text });
  return out;
}

function quatOf(line: string): Quat {
  const f = line.trim().split(' ');
  return quatNormalize([Number(f[1]), Number(f[2]), Number(f[3]), Number(f[4])]);
}

describe('cFixed', () => {
  it('prints as printf("%.3f") does, sign of small negatives included', () => {
    expect(cFixed(1, 3)).toBe('1.000');
    expect(cFixed(-0.0001, 3)).toBe('-0.000');
    expect(cFixed(-0, 3)).toBe('-0.000');
    expect(cFixed(0.12345678, 5)).toBe('0.12346');
  });
});

describe('OrientationFirmware (IMU homework starter)', () => {
  it('boots silent for 2.75 s, measures the bias, then prints INFO once a second and no orientation', () => {
    const fw = new OrientationFirmware();
    const lines = run(fw, 8);
    expect(lines[0]).toMatchObject({ line: 'Measuring bias\n' });
    expect(lines[0].t).toBeGreaterThanOrEqual(2.75);
    const info = lines.slice(1);
    // 1 s of measuring, then the first block 1 s after set-up: blocks at ~4.8, 5.8, 6.8, 7.8 s.
    expect(info.length).toBe(4 * 5);
    expect(info[0].t).toBeGreaterThan(4.7);
    for (let b = 0; b < 4; b++) {
      const block = info.slice(b * 5, b * 5 + 5).map((l) => l.line.trim().split(' '));
      expect(block.map((f) => f[0])).toEqual(['nReads/sec:', 'GYR_BIAS:', 'GYR_VAR:', 'ACC_BIAS:', 'ACC_VAR:']);
      if (b > 0) {
        const n = Number(block[0][1]);
        expect(n).toBeGreaterThan(90); // delay(10) + the I2C read: ~95 per second
        expect(n).toBeLessThan(100);
      }
      for (const f of block.slice(1, 3)) expect(f.slice(1).every((x) => NUM5.test(x))).toBe(true);
      for (const f of block.slice(3)) expect(f.slice(1).every((x) => NUM3.test(x))).toBe(true);
      expect(info[b * 5].line.endsWith('\n') && !info[b * 5].line.endsWith('\r\n')).toBe(true);
    }
    // The measured bias is the chip's (0.4, −0.3, 0.6 deg/s); a flat board's mean acceleration is +g on z.
    const bias = info[1].line.trim().split(' ').slice(1).map(Number);
    expect(bias[0]).toBeCloseTo(0.4, 1);
    expect(bias[1]).toBeCloseTo(-0.3, 1);
    expect(bias[2]).toBeCloseTo(0.6, 1);
    const acc = info[3].line.trim().split(' ').slice(1).map(Number);
    expect(acc[2]).toBeCloseTo(9.807, 1);
  });

  it('streams QG/EA/QC triples at ~95 Hz after "2", each to 3 decimals, QC levelling a flat board', () => {
    const fw = new OrientationFirmware();
    run(fw, 4);
    fw.receive('2');
    const lines = run(fw, 3).map((l) => l.line);
    const heads = lines.map((l) => l.split(' ')[0]);
    const start = heads.indexOf('QG');
    const triples = lines.slice(start);
    expect(triples.length % 3).toBe(0);
    for (let i = 0; i < triples.length; i += 3) {
      expect(triples.slice(i, i + 3).map((l) => l.split(' ')[0])).toEqual(['QG', 'EA', 'QC']);
      expect(triples[i].trim().split(' ').slice(1).every((x) => NUM3.test(x))).toBe(true);
    }
    expect(triples.length / 3 / 3).toBeGreaterThan(85);
    expect(triples.length / 3 / 3).toBeLessThan(100);
    // A flat board (sensor z up): QC turns sensor z onto the course's up (y); EA pitch −90°.
    const qc = quatOf(triples[triples.length - 1]);
    const up = quatRotate(qc, [0, 0, 1]);
    expect(up[1]).toBeGreaterThan(0.999);
    const ea = triples[triples.length - 2].trim().split(' ').map(Number);
    expect(Math.abs(ea[1])).toBeCloseTo(90, 0);
  });

  it('EA and FLAT follow the documented conventions for a tilted board', () => {
    // Pitched by +30° about x then rolled by +20° about z: sensor → world is Ry(0)·Rx(p)·Rz(r).
    const p = 30 * DEG;
    const r = 20 * DEG;
    const q = quatMultiply([Math.cos(p / 2), Math.sin(p / 2), 0, 0], [Math.cos(r / 2), 0, 0, Math.sin(r / 2)]);
    const fw = new OrientationFirmware({ motion: still(q), accNoise: 0, gyroNoiseDps: 0 });
    run(fw, 4);
    fw.receive('2');
    const ea = run(fw, 0.5)
      .map((l) => l.line)
      .filter((l) => l.startsWith('EA'))
      .pop()!;
    const [, pitch, yaw, roll] = ea.trim().split(' ').map(Number);
    expect(pitch).toBeCloseTo(30, 1);
    expect(yaw).toBe(0);
    expect(roll).toBeCloseTo(20, 1);
    fw.receive('1');
    const flat = run(fw, 0.5)
      .map((l) => l.line)
      .filter((l) => l.startsWith('FLAT'))
      .pop()!;
    expect(Number(flat.split(' ')[2])).toBeCloseTo(Math.atan2(Math.sin(r) * Math.cos(p), Math.cos(r) * Math.cos(p)) / DEG, 1);
  });

  it('QG follows a turn about the world up axis; r resets it; b measures again in silence', () => {
    const motion = yawSwing(45, 4, FLAT_ON_DESK, 5);
    const fw = new OrientationFirmware({ motion });
    run(fw, 4.5);
    fw.receive('2r');
    run(fw, 0.5);
    // QG from identity at ~4.5 s (at rest) = q_true(4.5)⁻¹ ⊗ q_true(t).
    const lines = run(fw, 1.5).filter((l) => l.line.startsWith('QG'));
    const last = lines[lines.length - 1];
    const expected = quatMultiply(quatConjugate(motion(4.5).q), motion(last.t).q);
    expect(quatAngleBetween(quatOf(last.line), expected)).toBeLessThan(2 * DEG);
    fw.receive('b');
    const after = run(fw, 1.5);
    const m = after.findIndex((l) => l.line === 'Measuring bias\n');
    expect(m).toBeGreaterThanOrEqual(0);
    // 1000 samples at 1 kHz: about a second with nothing printed.
    expect(after[m + 1].t - after[m].t).toBeGreaterThan(0.95);
  });

  it('prints the I2C warning with \\r\\n when the bus was stuck at power-up', () => {
    const lines = run(new OrientationFirmware({ i2cProblem: true }), 3).map((l) => l.line);
    expect(lines[0]).toBe('WARNING: I2C problem, try unplugging your VRduino and plugging it back in!\r\n');
    expect(lines[1]).toBe('Measuring bias\n');
  });
});

describe('PoseFirmware (pose-tracking homework)', () => {
  it('streams BS, NP, PS, QH, PD and QC from boot; digits 0-2 change the base-station mode', () => {
    const fw = new PoseFirmware();
    const lines = run(fw, 5).map((l) => l.line);
    expect(lines.some((l) => /^(nReads|GYR_BIAS|Measuring)/.test(l))).toBe(false);
    const firstQc = lines.findIndex((l) => l.startsWith('QC'));
    expect(lines.slice(firstQc - 5, firstQc + 1).map((l) => l.split(' ')[0])).toEqual(['BS', 'NP', 'PS', 'QH', 'PD', 'QC']);
    expect(lines.find((l) => l.startsWith('NP'))).toBe('NP 1 1 1 1 1 1 1 1 \r\n');
    expect(lines.find((l) => l.startsWith('BS'))).toBe('BS 2.000 -1.000 1\n');
    fw.receive('0');
    expect(run(fw, 0.2).find((l) => l.line.startsWith('BS'))?.line).toBe('BS 2.000 -1.000 0\n');
  });

  it('without a base station in view streams only QC', () => {
    const lines = run(new PoseFirmware({ baseStation: false }), 5).map((l) => l.line.split(' ')[0]);
    expect(new Set(lines)).toEqual(new Set(['QC']));
  });
});
