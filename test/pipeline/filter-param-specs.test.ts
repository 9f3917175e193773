import { describe, it, expect } from 'vitest';
import { EventEmitter } from 'node:events';
import { describeParams, FILTER_PARAM_RANGES } from '../../server/src/pipeline/filter-param-specs.js';
import { listFilters } from '../../server/src/fusion/filter-registry.js';
import { Pipeline } from '../../server/src/pipeline/pipeline.js';
import type { ByteSource, SourceStatus } from '../../server/src/sources/byte-source.js';

class IdleSource extends EventEmitter implements ByteSource {
  readonly kind = 'simulate' as const;
  start(): void {}
  async stop(): Promise<void> {}
  write(): boolean {
    return false;
  }
  status(): SourceStatus {
    return { kind: 'simulate', name: 'idle', state: 'open', reconnects: 0 };
  }
}

describe('filter param specs', () => {
  it('names only real numeric params, with the default inside [min, max] and a unit', () => {
    const byName = new Map(listFilters().map((f) => [f.name, f.defaultParams as Record<string, unknown>]));
    for (const [filter, ranges] of Object.entries(FILTER_PARAM_RANGES)) {
      const defaults = byName.get(filter);
      expect(defaults, filter).toBeDefined();
      for (const [key, r] of Object.entries(ranges)) {
        const v = defaults![key];
        expect(typeof v, `${filter}.${key}`).toBe('number');
        expect(r.min).toBeLessThan(r.max);
        expect(v as number).toBeGreaterThanOrEqual(r.min);
        expect(v as number).toBeLessThanOrEqual(r.max);
        expect(typeof r.unit).toBe('string');
      }
    }
    // Every numeric param of every filter has a range.
    for (const f of listFilters()) {
      for (const [key, v] of Object.entries(f.defaultParams)) if (typeof v === 'number') expect(FILTER_PARAM_RANGES[f.name]?.[key], `${f.name}.${key}`).toBeDefined();
    }
  });

  it('describes numbers with range and unit, and booleans', () => {
    expect(describeParams('madgwick', { beta: 0.1, useMag: true }, { beta: 0.041, useMag: true })).toEqual({
      beta: { type: 'number', value: 0.1, default: 0.041, min: 0, max: 1, unit: 'rad/s', label: 'beta', doc: '' },
      useMag: { type: 'boolean', value: true, default: true, label: 'useMag', doc: '' },
    });
  });

  it("hello carries the spec form, with the values last set by set_params", () => {
    const p = new Pipeline(new IdleSource(), { startupBias: false });
    const before = p.hello() as { filters: Array<{ name: string; params: Record<string, unknown> }> };
    expect(before.filters.find((f) => f.name === 'vqf')!.params.tauAcc).toMatchObject({ value: 3, min: 0, max: 30, unit: 's' });
    expect(before.filters.find((f) => f.name === 'vqf')!.params.motionBiasEstEnabled).toMatchObject({ type: 'boolean', value: true });
    p.command({ cmd: 'setParams', params: { tauAcc: 1.5 } });
    const after = p.hello() as typeof before;
    expect(after.filters.find((f) => f.name === 'vqf')!.params.tauAcc).toMatchObject({ value: 1.5 });
  });
});
