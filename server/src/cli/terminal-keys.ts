/**
 * Keys typed into `serve`'s terminal, as the course's own server read them: raw mode (no Enter
 * needed), every key handed on at once; Ctrl-C (which raw mode no longer turns into SIGINT) stops.
 */
import type { KeyInput } from './cli-io.js';

const CTRL_C = 0x03;

/** Reads keys until the returned function is called (which restores the terminal). */
export function readTerminalKeys(input: KeyInput, onKeys: (keys: Buffer) => void, onInterrupt: () => void): () => void {
  const onData = (data: Buffer): void => {
    const i = data.indexOf(CTRL_C);
    if (i >= 0) {
      if (i > 0) onKeys(data.subarray(0, i));
      onInterrupt();
      return;
    }
    onKeys(data);
  };
  input.setRawMode(true);
  input.on('data', onData);
  input.resume();
  return () => {
    input.off('data', onData);
    input.setRawMode(false);
    input.pause();
  };
}
