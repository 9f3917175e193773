/** `imu-bridge synth`: a dataset trial → the raw dump our firmware would send for that motion. */
import { writeFileSync } from 'node:fs';
import type { Command } from 'commander';
import { ImuError } from '../errors.js';
import { readTrial } from '../dataset/trial-reader.js';
import { synthDump } from '../dataset/synth-dump.js';
import type { CliIo } from './cli-io.js';
import { checkInputFile } from './input-file-check.js';

/** Writes `synthDump(readTrial(trialPath))` to `out`; returns the byte count. */
export function synthToFile(trialPath: string, out: string): number {
  checkInputFile(trialPath, 'synth', ['trial-csv'], 'trial');
  const dump = synthDump(readTrial(trialPath));
  try {
    writeFileSync(out, dump);
  } catch (err) {
    throw new ImuError('IMU_ERR_FILE', `cannot write '${out}': ${(err as Error).message}`, { path: out });
  }
  return dump.length;
}

/** Adds `synth` to `program`. */
export function registerSynthCommand(program: Command, io: CliIo): void {
  program
    .command('synth')
    .description('synthesise the raw dump a device would send for a dataset trial')
    .argument('<trial>', 'trial CSV (.csv or .csv.gz)')
    .requiredOption('--out <file>', 'dump file to write')
    .action((trial: string, o: { out: string }) => {
      io.out(`${o.out}: ${synthToFile(trial, o.out)} bytes`);
    });
}
