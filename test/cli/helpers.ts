/** An in-memory CliIo for running CLI commands in-process. */
import type { CliIo } from '../../server/src/cli/cli-io.js';

export interface BufferIo extends CliIo {
  stdout: string;
  stderr: string;
  /** Resolves `interrupted()` (like Ctrl-C). */
  interrupt(): void;
}

export function bufferIo(): BufferIo {
  let fire: () => void = () => undefined;
  const stop = new Promise<void>((res) => (fire = res));
  const io: BufferIo = {
    stdout: '',
    stderr: '',
    isTTY: false,
    out: (t) => void (io.stdout += t.endsWith('\n') ? t : t + '\n'),
    err: (t) => void (io.stderr += t.endsWith('\n') ? t : t + '\n'),
    interrupted: () => stop,
    interrupt: () => fire(),
  };
  return io;
}
