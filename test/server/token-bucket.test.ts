import { describe, it, expect } from 'vitest';
import { TokenBucket } from '../../server/src/server/token-bucket.js';

describe('TokenBucket', () => {
  it('allows a burst, then refills at the rate', () => {
    let now = 0;
    const b = new TokenBucket(50, 50, () => now);
    for (let i = 0; i < 50; i++) expect(b.take()).toBe(true);
    expect(b.take()).toBe(false);
    now += 100; // 5 tokens
    for (let i = 0; i < 5; i++) expect(b.take()).toBe(true);
    expect(b.take()).toBe(false);
    now += 10_000;
    for (let i = 0; i < 50; i++) expect(b.take()).toBe(true);
    expect(b.take()).toBe(false);
  });
});
