import { describe, it, expect } from 'vitest';
import { existsSync, openSync, closeSync, writeSync, readSync } from 'node:fs';
import { openPtyPair, closeAllPtyPairs } from './pty.js';

describe('pty helper', () => {
  it('links two ends, unplugs and replugs at the same paths, and leaves nothing behind', async () => {
    const pair = await openPtyPair();
    const other = await openPtyPair();
    expect(pair.a).not.toBe(other.a);
    expect(existsSync(pair.a) && existsSync(pair.b)).toBe(true);
    // Raw, no echo: bytes written to b come out of a unchanged.
    const a = openSync(pair.a, 'r+');
    const b = openSync(pair.b, 'r+');
    writeSync(b, Buffer.from([0x00, 0x0a, 0x0d, 0x03, 0xff]));
    const buf = Buffer.alloc(5);
    let got = 0;
    const deadline = Date.now() + 2000;
    while (got < 5 && Date.now() < deadline) {
      try {
        got += readSync(a, buf, got, 5 - got, null);
      } catch {
        await new Promise((r) => setTimeout(r, 5));
      }
    }
    expect([...buf]).toEqual([0x00, 0x0a, 0x0d, 0x03, 0xff]);
    closeSync(a);
    closeSync(b);

    await pair.kill();
    expect(pair.alive).toBe(false);
    expect(existsSync(pair.a) || existsSync(pair.b)).toBe(false);
    await pair.kill(); // idempotent
    await pair.restart();
    expect(pair.alive).toBe(true);
    expect(existsSync(pair.a) && existsSync(pair.b)).toBe(true);
    await closeAllPtyPairs();
    expect(pair.alive || other.alive).toBe(false);
    expect(existsSync(pair.a) || existsSync(other.a)).toBe(false);
  });
});
