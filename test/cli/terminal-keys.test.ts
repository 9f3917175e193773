import { describe, expect, it } from 'vitest';
import { EventEmitter } from 'node:events';
import { readTerminalKeys } from '../../server/src/cli/terminal-keys.js';

class FakeTty extends EventEmitter {
  raw: boolean[] = [];
  flowing = false;
  setRawMode(r: boolean): this {
    this.raw.push(r);
    return this;
  }
  resume(): this {
    this.flowing = true;
    return this;
  }
  pause(): this {
    this.flowing = false;
    return this;
  }
}

describe('readTerminalKeys', () => {
  it('reads keys in raw mode, hands them on as typed, stops on Ctrl-C and restores the terminal', () => {
    const tty = new FakeTty();
    const keys: string[] = [];
    let interrupted = 0;
    const stop = readTerminalKeys(tty, (k) => keys.push(k.toString()), () => interrupted++);
    expect(tty.raw).toEqual([true]);
    tty.emit('data', Buffer.from('2'));
    tty.emit('data', Buffer.from('rb'));
    tty.emit('data', Buffer.from('5\u0003x'));
    expect(keys).toEqual(['2', 'rb', '5']);
    expect(interrupted).toBe(1);
    stop();
    expect(tty.raw).toEqual([true, false]);
    expect(tty.flowing).toBe(false);
    tty.emit('data', Buffer.from('1'));
    expect(keys).toHaveLength(3);
  });
});
