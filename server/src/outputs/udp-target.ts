/** The receiver of a UDP output (opentrack, SlimeVR): checked once, written one way. */
import { isIP } from 'node:net';
import { checkOption } from '../errors.js';

/** Throws IMU_ERR_BAD_OPTION naming `host` or `port` unless they are an IP literal (or localhost) and a UDP port. */
export function checkUdpTarget(host: string, port: number): void {
  checkOption(Number.isInteger(port) && port >= 1 && port <= 65535, 'port', `${port} is not a UDP port 1..65535`);
  checkOption(host === 'localhost' || isIP(host) !== 0, 'host', `'${host}' is not an IP address (or localhost)`);
}

/** `host:port`, IPv6 in brackets. */
export function formatUdpTarget(host: string, port: number): string {
  return `${host.includes(':') ? `[${host}]` : host}:${port}`;
}
