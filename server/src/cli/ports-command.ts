/** `imu-bridge ports`: the serial ports, Teensys marked. */
import type { Command } from 'commander';
import { formatPortTable, listPorts } from '../sources/port-finder.js';
import type { CliIo } from './cli-io.js';

/** Adds `ports` to `program`. */
export function registerPortsCommand(program: Command, io: CliIo): void {
  program
    .command('ports')
    .description('list serial ports (Teensys marked)')
    .action(async () => {
      const ports = await listPorts();
      io.out(formatPortTable(ports));
      if (ports.reason) io.err(`${ports.reason.code}: ${ports.reason.message}`);
    });
}
