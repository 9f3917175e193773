/**
 * USB identity of serial ports read straight from Linux sysfs. `SerialPort.list()` takes VID, PID
 * and serial number from udev; in containers and minimal systems without udev it returns the
 * ports bare (or fails), and a Teensy could not be recognised. The kernel still exposes the
 * descriptors: /sys/class/tty/ttyACM0/device is the USB interface, its parent the USB device
 * with idVendor, idProduct, serial and manufacturer files.
 */
import { readdirSync, readFileSync, realpathSync } from 'node:fs';
import { basename, dirname, join } from 'node:path';
import type { RawPortInfo } from './port-info.js';

/** Reads one sysfs attribute file, trimmed, or undefined when absent/unreadable. */
function readAttr(dir: string, name: string): string | undefined {
  try {
    const v = readFileSync(join(dir, name), 'utf8').trim();
    return v === '' ? undefined : v;
  } catch {
    return undefined;
  }
}

/** USB descriptors of the tty device behind `/dev/NAME`, or `{ path }` alone when not USB. */
export function sysfsPortInfo(path: string, sysRoot = '/sys'): RawPortInfo {
  const info: RawPortInfo = { path };
  let dir: string;
  try {
    dir = realpathSync(join(sysRoot, 'class', 'tty', basename(path), 'device'));
  } catch {
    return info;
  }
  // Walk up from the interface to the first ancestor that carries the device descriptor.
  for (let i = 0; i < 4 && dir !== dirname(dir); i++, dir = dirname(dir)) {
    const vendorId = readAttr(dir, 'idVendor');
    if (vendorId === undefined) continue;
    info.vendorId = vendorId;
    info.productId = readAttr(dir, 'idProduct');
    info.serialNumber = readAttr(dir, 'serial');
    info.manufacturer = readAttr(dir, 'manufacturer');
    break;
  }
  return info;
}

/** USB CDC-ACM serial ports (`/dev/ttyACM*`, where a Teensy appears) found in sysfs. */
export function listSysfsAcmPorts(sysRoot = '/sys', devRoot = '/dev'): RawPortInfo[] {
  let names: string[];
  try {
    names = readdirSync(join(sysRoot, 'class', 'tty')).filter((n) => /^ttyACM\d+$/.test(n));
  } catch {
    return [];
  }
  return names.sort().map((n) => sysfsPortInfo(join(devRoot, n), sysRoot));
}
