import { describe, it, expect } from 'vitest';
import { createFilter, DEFAULT_FILTER_NAME, listFilters } from '../../server/src/fusion/filter-registry.js';
import { quatIsFinite } from '../../server/src/math/quat.js';

const NAMES = ['vqf', 'madgwick', 'mahony', 'complementary', 'accel-tilt', 'gyro', 'flatland'];

describe('filter registry', () => {
  it('lists every filter once, the default first, with its defaults', () => {
    const list = listFilters();
    expect(list.map((f) => f.name)).toEqual(NAMES);
    expect(list[0].name).toBe(DEFAULT_FILTER_NAME);
    for (const info of list) {
      expect(info.label.length).toBeGreaterThan(0);
      expect(info.description.length).toBeGreaterThan(0);
      const f = createFilter(info.name);
      expect(f.name).toBe(info.name);
      expect(f.usesMag).toBe(info.usesMag);
      expect(f.getParams()).toEqual(info.defaultParams);
    }
  });

  it('listFilters returns copies: changing one does not change the registry', () => {
    (listFilters()[1].defaultParams as Record<string, unknown>).beta = 99;
    expect((listFilters()[1].defaultParams as Record<string, unknown>).beta).not.toBe(99);
  });

  it('creates working filters with params over the defaults', () => {
    const f = createFilter('madgwick', { beta: 0.2, useMag: false });
    expect(f.getParams()).toEqual({ ...listFilters()[1].defaultParams, beta: 0.2, useMag: false });
    expect(f.usesMag).toBe(false);
    for (const name of NAMES) {
      const g = createFilter(name);
      for (let i = 0; i < 10; i++) g.update([0.1, 0.2, 0.3], [0, 0, 9.81], [0, 20, -40], 0.005);
      expect(quatIsFinite(g.getQuat())).toBe(true);
    }
  });

  it('an unknown name throws IMU_ERR_UNKNOWN_FILTER listing the valid names', () => {
    try {
      createFilter('kalman');
      expect.unreachable();
    } catch (err) {
      expect(err).toMatchObject({ code: 'IMU_ERR_UNKNOWN_FILTER' });
      for (const n of NAMES) expect((err as Error).message).toContain(n);
    }
  });

  it('bad params throw IMU_ERR_BAD_OPTION naming the param, for every filter', () => {
    expect(() => createFilter('madgwick', { beta: 'fast' })).toThrowError(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION', details: { option: 'beta' } }));
    expect(() => createFilter('mahony', { kp: -1 })).toThrowError(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION', details: { option: 'kp' } }));
    for (const name of NAMES) {
      expect(() => createFilter(name, { notAParam: 1 })).toThrowError(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION', details: { option: 'notAParam' } }));
      expect(() => createFilter(name, 42 as unknown as object)).toThrowError(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION' }));
    }
  });
});

// Names from a page or a config: Object.prototype members are unknown names like any other.
const PROTO_NAMES = ['__proto__', 'constructor', 'toString', 'hasOwnProperty', 'valueOf', 'isPrototypeOf'];

describe('filter registry: names that are Object.prototype members', () => {
  it.each(PROTO_NAMES)('filter name %s is IMU_ERR_UNKNOWN_FILTER', (name) => {
    expect(() => createFilter(name)).toThrowError(expect.objectContaining({ code: 'IMU_ERR_UNKNOWN_FILTER' }));
  });

  it.each(PROTO_NAMES)('param name %s is refused by every filter, at creation and on setParams, and changes nothing', (key) => {
    for (const { name, defaultParams } of listFilters()) {
      // JSON.parse makes '__proto__' an own key, as a WebSocket message would.
      for (const value of [5, true, {}, 'x']) {
        const params = JSON.parse(`{${JSON.stringify(key)}: ${JSON.stringify(value)}}`) as object;
        expect(() => createFilter(name, params), `${name} ${key}=${JSON.stringify(value)}`).toThrowError(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION' }));
        const f = createFilter(name);
        expect(() => f.setParams(params)).toThrowError(expect.objectContaining({ code: 'IMU_ERR_BAD_OPTION' }));
        expect(f.getParams()).toEqual(defaultParams);
        expect(Object.getPrototypeOf(f.getParams())).toBe(Object.prototype);
        // Still creatable with its own params afterwards (the page's last params are re-applied on a switch).
        expect(createFilter(name, f.getParams()).getParams()).toEqual(defaultParams);
      }
    }
  });
});
