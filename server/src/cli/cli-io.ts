/** Where CLI commands print, and the errors that choose the exit code. */

/** Output channels of a CLI run (process streams, or buffers in tests). */
export interface CliIo {
  out(text: string): void;
  err(text: string): void;
  /** stderr is a terminal (progress bars only then). */
  isTTY: boolean;
  /** Keyboard input of an interactive terminal (absent when stdin is not a TTY, and in tests). */
  keys?: KeyInput;
  /** Resolves when the user asks to stop (Ctrl-C / SIGTERM); long-running commands await it. */
  interrupted(): Promise<void>;
}

/** A terminal's key input: raw mode on/off and the typed bytes. */
export interface KeyInput {
  setRawMode(raw: boolean): unknown;
  on(event: 'data', f: (data: Buffer) => void): unknown;
  off(event: 'data', f: (data: Buffer) => void): unknown;
  resume(): unknown;
  pause(): unknown;
}

/** A usage error: exit code 2. */
export class UsageError extends Error {
  constructor(message: string) {
    super(message);
    this.name = 'UsageError';
  }
}

/** Signals that stop a long-running command cleanly (a closed terminal sends SIGHUP: the recording must survive it too). */
const STOP_SIGNALS = ['SIGINT', 'SIGTERM', 'SIGHUP'] as const;

/** The io of the real process; the first SIGINT/SIGTERM/SIGHUP resolves `interrupted`. */
export function processIo(): CliIo {
  let stop: Promise<void> | null = null;
  return {
    out: (t) => void process.stdout.write(t.endsWith('\n') ? t : t + '\n'),
    err: (t) => void process.stderr.write(t.endsWith('\n') ? t : t + '\n'),
    isTTY: process.stderr.isTTY === true,
    ...(process.stdin.isTTY === true ? { keys: process.stdin } : {}),
    interrupted: () =>
      (stop ??= new Promise<void>((res) => {
        const done = (): void => {
          for (const sig of STOP_SIGNALS) process.off(sig, done);
          res();
        };
        for (const sig of STOP_SIGNALS) process.on(sig, done);
      })),
  };
}

/** Parses a number option, or throws a UsageError naming it. */
export function numberOption(name: string, value: string, min: number, max: number, integer = false): number {
  const v = Number(value);
  if (value.trim() === '' || !Number.isFinite(v) || v < min || v > max || (integer && !Number.isInteger(v))) {
    throw new UsageError(`option '--${name}': expected ${integer ? 'an integer' : 'a number'} in ${min}..${max}, got '${value}'`);
  }
  return v;
}

/** Parses an option that takes one of `allowed` (numbers or names), or throws a UsageError naming it. */
export function choiceOption<T extends string | number>(name: string, value: string, allowed: readonly T[]): T {
  const found = allowed.find((a) => String(a) === value.trim());
  if (found === undefined) throw new UsageError(`option '--${name}': expected one of ${allowed.join(', ')}, got '${value}'`);
  return found;
}
