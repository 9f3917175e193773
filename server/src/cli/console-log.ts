/** Server log lines for the console: time, level, message (codes are part of the message). */
import type { ImuErrorCode } from '../errors.js';
import type { LogLevel } from '../contract/ws-messages.js';
import type { CliIo } from './cli-io.js';

/** A log function writing `HH:MM:SS.mmm level message [code]` to stderr of `io`. */
export function consoleLog(io: CliIo): (level: LogLevel, message: string, code?: ImuErrorCode) => void {
  return (level, message, code) => {
    const t = new Date().toISOString().slice(11, 23);
    const tag = code !== undefined && !message.startsWith(code) ? ` [${code}]` : '';
    io.err(`${t} ${level.padEnd(5)} ${message}${tag}`);
  };
}
