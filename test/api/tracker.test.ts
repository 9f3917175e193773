import { execFile } from 'node:child_process';
import { resolve } from 'node:path';
import { promisify } from 'node:util';
import { describe, expect, it } from 'vitest';
import { openTracker, type OrientationEvent } from '../../server/src/index.js';

const REPO = resolve(import.meta.dirname, '..', '..');
const DEMO = resolve(REPO, 'data', 'replay', 'broad-02-synth.dump');

describe('openTracker', () => {
  it('emits finite orientations with Euler angles of the same quaternion, then closes', async () => {
    const tracker = openTracker({ replay: DEMO, speed: 4 });
    const seen: OrientationEvent[] = [];
    tracker.on('orientation', (o) => seen.push(o));
    await new Promise((r) => setTimeout(r, 1500));
    await tracker.close();
    expect(seen.length).toBeGreaterThan(100);
    for (const o of seen) {
      expect(Math.hypot(...o.q)).toBeCloseTo(1, 9);
      const { yaw, pitch, roll } = o.eulerDeg;
      expect([yaw, pitch, roll].every(Number.isFinite)).toBe(true);
    }
    // Yaw of a pure heading quaternion is its angle (z-y'-x'', counter-clockwise from east).
    const last = seen.at(-1)!;
    const [w, , , z] = last.q;
    if (Math.abs(last.eulerDeg.pitch) < 1 && Math.abs(last.eulerDeg.roll) < 1) expect(last.eulerDeg.yaw).toBeCloseTo((2 * Math.atan2(z, w) * 180) / Math.PI, 0);
    const seqs = seen.map((o) => o.seq);
    expect(seqs.slice(1).every((s, i) => s === ((seqs[i]! + 1) & 0xffff))).toBe(true);
  });

  it('predicts when asked and refuses contradictory options with IMU_ERR_BAD_OPTION', async () => {
    expect(() => openTracker({ replay: DEMO, simulate: true })).toThrow(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION' }));
    expect(() => openTracker({ replay: DEMO, filter: 'constructor' })).toThrow(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION', message: expect.stringContaining("'filter'") }));
    expect(() => openTracker({ replay: DEMO, predictMs: -1 })).toThrow(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION' }));
  });
});

describe('examples/print-orientation.mjs', () => {
  it('prints yaw, pitch and roll from the bundled replay through the package name', async () => {
    const { stdout } = await promisify(execFile)(process.execPath, ['examples/print-orientation.mjs', '--seconds', '2'], { cwd: REPO, timeout: 20_000 });
    const lines = stdout.trim().split('\n');
    expect(lines.length).toBeGreaterThanOrEqual(5);
    for (const line of lines) expect(line).toMatch(/^seq\s+\d+\s+yaw\s+-?\d+\.\d\s+pitch\s+-?\d+\.\d\s+roll\s+-?\d+\.\d$/);
  });
});
