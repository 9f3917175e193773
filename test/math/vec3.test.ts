import { describe, it, expect } from 'vitest';
import {
  vec3, vec3Add, vec3Copy, vec3Cross, vec3Dot, vec3IsFinite, vec3IsFiniteNonZero, vec3Norm, vec3Normalize, vec3Scale, vec3Set, vec3Sub,
} from '../../server/src/math/vec3.js';

describe('vec3', () => {
  it('constructs, copies and sets', () => {
    expect(vec3()).toEqual([0, 0, 0]);
    const a = vec3(1, 2, 3);
    const b = vec3Copy(a);
    b[0] = 9;
    expect(a).toEqual([1, 2, 3]);
    expect(vec3Set(b, 4, 5, 6)).toBe(b);
    expect(b).toEqual([4, 5, 6]);
  });

  it('adds, subtracts, scales and dots', () => {
    expect(vec3Add([1, 2, 3], [4, 5, 6])).toEqual([5, 7, 9]);
    expect(vec3Sub([1, 2, 3], [4, 5, 6])).toEqual([-3, -3, -3]);
    expect(vec3Scale([1, -2, 3], 2)).toEqual([2, -4, 6]);
    expect(vec3Dot([1, 2, 3], [4, 5, 6])).toBe(32);
  });

  it('cross product is right-handed and safe when out aliases an input', () => {
    expect(vec3Cross([1, 0, 0], [0, 1, 0])).toEqual([0, 0, 1]);
    expect(vec3Cross([0, 1, 0], [0, 0, 1])).toEqual([1, 0, 0]);
    const a: [number, number, number] = [1, 2, 3];
    vec3Cross(a, [4, 5, 6], a);
    expect(a).toEqual([-3, 6, -3]);
  });

  it('normalises, and a zero or non-finite vector becomes [0, 0, 0] instead of NaN', () => {
    expect(vec3Norm([3, 4, 12])).toBe(13);
    const n = vec3Normalize([3, 4, 12]);
    expect(vec3Norm(n)).toBeCloseTo(1, 15);
    expect(vec3Normalize([0, 0, 0])).toEqual([0, 0, 0]);
    expect(vec3Normalize([NaN, 1, 1])).toEqual([0, 0, 0]);
    expect(vec3Normalize([Infinity, 1, 1])).toEqual([0, 0, 0]);
    expect(vec3Norm(vec3Normalize([1e-200, 0, 0]))).toBeCloseTo(1, 15);
  });

  it('isFinite rejects NaN and infinities', () => {
    expect(vec3IsFinite([1, 2, 3])).toBe(true);
    expect(vec3IsFinite([1, NaN, 3])).toBe(false);
    expect(vec3IsFinite([1, 2, -Infinity])).toBe(false);
  });

  it('vec3IsFiniteNonZero: a usable direction only (not zero, not NaN/∞; a norm that underflows counts as zero)', () => {
    expect(vec3IsFiniteNonZero([0, 0, 9.81])).toBe(true);
    expect(vec3IsFiniteNonZero([1e-150, 0, 0])).toBe(true);
    expect(vec3IsFiniteNonZero([1e-200, 0, 0])).toBe(false);
    expect(vec3IsFiniteNonZero([0, 0, 0])).toBe(false);
    expect(vec3IsFiniteNonZero([NaN, 0, 1])).toBe(false);
    expect(vec3IsFiniteNonZero([Infinity, 0, 0])).toBe(false);
  });
});
