/** The `imu-bridge` command line: sub-commands, exit codes (0 ok, 1 runtime error, 2 usage error). */
import { Command, CommanderError } from 'commander';
import { ImuError } from '../errors.js';
import { processIo, UsageError, type CliIo } from './cli-io.js';
import { registerServeCommand } from './serve-command.js';
import { registerRecordCommand } from './record-command.js';
import { registerSynthCommand } from './synth-command.js';
import { registerFuseCommand } from './fuse-command.js';
import { registerEvalCommand } from './eval-command.js';
import { registerPortsCommand } from './ports-command.js';
import { registerCalibrateCommand } from './calibrate-command.js';

/** Exit codes. */
export const EXIT_OK = 0;
export const EXIT_RUNTIME = 1;
export const EXIT_USAGE = 2;

/** The program with every sub-command. */
export function buildProgram(io: CliIo): Command {
  const program = new Command('imu-bridge')
    .description('IMU head tracker bridge: serial → fusion → WebSocket, and offline tools')
    .version('0.1.0')
    .showHelpAfterError()
    .exitOverride()
    .configureOutput({ writeOut: (s) => io.out(s.replace(/\n$/, '')), writeErr: (s) => io.err(s.replace(/\n$/, '')) });
  registerServeCommand(program, io);
  registerRecordCommand(program, io);
  registerSynthCommand(program, io);
  registerFuseCommand(program, io);
  registerEvalCommand(program, io);
  registerCalibrateCommand(program, io);
  registerPortsCommand(program, io);
  const configure = (cmd: Command): void => {
    for (const c of cmd.commands) {
      c.exitOverride().showHelpAfterError().configureOutput({ writeOut: (s) => io.out(s.replace(/\n$/, '')), writeErr: (s) => io.err(s.replace(/\n$/, '')) });
      configure(c);
    }
  };
  configure(program);
  return program;
}

/** Runs the CLI with `args` (without node and script); resolves with the exit code. */
export async function runCli(args: string[], io: CliIo = processIo()): Promise<number> {
  const program = buildProgram(io);
  try {
    await program.parseAsync(args, { from: 'user' });
    return EXIT_OK;
  } catch (err) {
    if (err instanceof CommanderError) {
      if (err.code === 'commander.helpDisplayed' || err.code === 'commander.version' || err.code === 'commander.help') return EXIT_OK;
      return EXIT_USAGE;
    }
    if (err instanceof UsageError) {
      io.err(`error: ${err.message}`);
      return EXIT_USAGE;
    }
    if (err instanceof ImuError) {
      io.err(`error ${err.code}: ${err.message}`);
      return EXIT_RUNTIME;
    }
    io.err(`error: ${(err as Error)?.stack ?? String(err)}`);
    return EXIT_RUNTIME;
  }
}

/** Entry point for bin/imu-bridge.js. */
export async function main(): Promise<void> {
  const code = await runCli(process.argv.slice(2));
  process.exitCode = code;
  // A finished command exits even if a serial port or timer still holds the loop; output flushes first.
  setTimeout(() => process.exit(code), 300).unref();
}
