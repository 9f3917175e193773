/** The `imu-bridge` command line: sub-commands, exit codes (0 ok, 1 runtime error, 2 usage error). */
import { Command, CommanderError } from 'commander';
import { ImuError } from '../errors.js';
import { PACKAGE_VERSION } from '../package-info.js';
import { processIo, UsageError, type CliIo } from './cli-io.js';

/** Exit codes. */
export const EXIT_OK = 0;
export const EXIT_RUNTIME = 1;
export const EXIT_USAGE = 2;

type Register = (program: Command, io: CliIo) => void;

/**
 * The sub-commands, each loaded only when it runs (or its help is asked for), so `--help` and a
 * quick command do not pay for serialport, ws and the filters. `summary` is the line in the list.
 */
const COMMANDS: ReadonlyArray<{ name: string; summary: string; load: () => Promise<Register> }> = [
  { name: 'serve', summary: 'run the tracker: read the IMU, fuse, serve the page and the WebSocket', load: async () => (await import('./serve-command.js')).registerServeCommand },
  { name: 'record', summary: 'record raw serial bytes to a dump file', load: async () => (await import('./record-command.js')).registerRecordCommand },
  { name: 'synth', summary: 'a dataset trial as the dump our firmware would send', load: async () => (await import('./synth-command.js')).registerSynthCommand },
  { name: 'fuse', summary: 'offline fusion of a dump or trial to a CSV of quaternions', load: async () => (await import('./fuse-command.js')).registerFuseCommand },
  { name: 'export', summary: 'every sample of a dump as CSV in SI units, with the fused orientation', load: async () => (await import('./export-command.js')).registerExportCommand },
  { name: 'eval', summary: 'score a filter on dataset trials (BROAD metric)', load: async () => (await import('./eval-command.js')).registerEvalCommand },
  { name: 'calibrate', summary: 'sensor calibration from recordings (mag, accel)', load: async () => (await import('./calibrate-command.js')).registerCalibrateCommand },
  { name: 'doctor', summary: 'check a board on the desk: port, firmware, rate, loss, sensors in a few poses', load: async () => (await import('./doctor-command.js')).registerDoctorCommand },
  { name: 'ports', summary: 'list serial ports, the likely Teensy marked', load: async () => (await import('./ports-command.js')).registerPortsCommand },
];

/** The program; only the sub-command named in `args` (or after `help`) is loaded in full. */
export async function buildProgram(io: CliIo, args: readonly string[] = []): Promise<Command> {
  const program = new Command('imu-bridge')
    .description('IMU head tracker bridge: serial → fusion → WebSocket, and offline tools')
    .version(PACKAGE_VERSION)
    .showHelpAfterError()
    .exitOverride()
    .configureOutput({ writeOut: (s) => io.out(s.replace(/\n$/, '')), writeErr: (s) => io.err(s.replace(/\n$/, '')) });
  const wanted = args[0] === 'help' ? args[1] : args[0];
  for (const c of COMMANDS) {
    if (c.name === wanted) (await c.load())(program, io);
    else program.command(c.name).summary(c.summary);
  }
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
  const program = await buildProgram(io, args);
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
