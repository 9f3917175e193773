import { describe, it, expect } from 'vitest';
import { ClockOffset, isLoopbackName } from '../../web/js/clock-offset.js';

describe('clock offset of a page on another machine', () => {
  it('same machine: offset 0 whatever the messages say', () => {
    const c = new ClockOffset(true);
    c.note(1000, 5000);
    expect(c.offsetMs).toBe(0);
  });

  it('the smallest receive − stamp difference over the last two windows', () => {
    const c = new ClockOffset(false, 1000);
    expect(c.offsetMs).toBeNaN();
    // Page clock 250 ms ahead; transit 3..20 ms.
    c.note(10_000, 10_000 - 250 - 20);
    c.note(10_100, 10_100 - 250 - 3);
    expect(c.offsetMs).toBe(253);
    // Next window: slower messages; the previous window's minimum still counts.
    c.note(11_000, 11_000 - 250 - 15);
    expect(c.offsetMs).toBe(253);
    // Two windows on, the old minimum has aged out (a clock that drifted is followed).
    c.note(12_000, 12_000 - 260 - 5);
    expect(c.offsetMs).toBe(265);
  });

  it('loopback names', () => {
    for (const h of ['localhost', '127.0.0.1', '127.1.2.3', '[::1]']) expect(isLoopbackName(h)).toBe(true);
    for (const h of ['192.168.1.20', 'myhost.local', '10.0.0.1']) expect(isLoopbackName(h)).toBe(false);
  });
});
