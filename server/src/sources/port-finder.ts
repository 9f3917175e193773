/**
 * Serial port discovery: lists ports with their USB identity, recognises a Teensy (PJRC's VID
 * 0x16C0, PID 0x0483 for USB serial) and formats the list for the `ports` command and for
 * "no device found" messages. Listing never throws: where udev is missing (containers, minimal
 * systems) `SerialPort.list()` can fail or return nothing, and the caller gets an empty list and
 * the reason instead.
 */
import { SerialPort } from 'serialport';
import { listSysfsAcmPorts, sysfsPortInfo } from './sysfs-usb.js';
import type { PortInfo, RawPortInfo } from './port-info.js';

/** PJRC's USB vendor id (Teensy). */
export const TEENSY_VENDOR_ID = '16c0';
/** Product id of a Teensy running USB serial. */
export const TEENSY_PRODUCT_ID = '0483';

/** Lists the raw ports; `SerialPort.list` unless a test injects another. */
export type PortLister = () => Promise<RawPortInfo[]>;

/** A port list; `reason` says why it is empty or partial (code `IMU_ERR_PORT_LIST`). */
export type PortList = PortInfo[] & { reason?: { code: 'IMU_ERR_PORT_LIST'; message: string } };

/** Normalises a USB id ("0x16C0", "16C0", "16c0") to 4-digit lower-case hex, or undefined. */
export function normalizeUsbId(id: string | undefined): string | undefined {
  if (id === undefined) return undefined;
  const hex = id.trim().toLowerCase().replace(/^0x/, '');
  return /^[0-9a-f]{1,4}$/.test(hex) ? hex.padStart(4, '0') : undefined;
}

/** Converts one raw entry: ids normalised, empty strings dropped, Teensy recognised. */
export function toPortInfo(raw: RawPortInfo): PortInfo {
  const vendorId = normalizeUsbId(raw.vendorId);
  const productId = normalizeUsbId(raw.productId);
  const info: PortInfo = { path: raw.path, isTeensy: vendorId === TEENSY_VENDOR_ID && productId === TEENSY_PRODUCT_ID };
  if (vendorId !== undefined) info.vendorId = vendorId;
  if (productId !== undefined) info.productId = productId;
  if (raw.manufacturer) info.manufacturer = raw.manufacturer;
  if (raw.serialNumber) info.serialNumber = raw.serialNumber;
  return info;
}

/** Where {@link listPorts} looks when udev is missing; tests point these at a fake tree. */
export interface SysfsRoots {
  sysRoot: string;
  devRoot: string;
}

/**
 * Lists serial ports; never throws. Ports the lister returns without USB ids are completed from
 * sysfs, and a failing or empty lister falls back to the CDC-ACM ports sysfs shows (a failure
 * is kept in `reason`).
 */
export async function listPorts(
  lister: PortLister = SerialPort.list,
  roots: SysfsRoots = { sysRoot: '/sys', devRoot: '/dev' },
): Promise<PortList> {
  let raw: RawPortInfo[];
  let failure: string | undefined;
  try {
    const listed = await lister();
    raw = (Array.isArray(listed) ? listed : [])
      .filter((p) => p !== null && typeof p === 'object' && typeof p.path === 'string' && p.path !== '')
      .map((p) => (p.vendorId ? p : { ...sysfsPortInfo(p.path, roots.sysRoot), ...definedFields(p) }));
    // Without udev the lister may see nothing at all although the kernel has the port.
    if (raw.length === 0) raw = listSysfsAcmPorts(roots.sysRoot, roots.devRoot);
  } catch (err) {
    failure = `cannot list serial ports: ${(err as Error).message ?? String(err)}`;
    raw = listSysfsAcmPorts(roots.sysRoot, roots.devRoot);
  }
  const list: PortList = raw.map(toPortInfo);
  if (failure !== undefined) {
    list.reason = { code: 'IMU_ERR_PORT_LIST', message: `${failure}${list.length > 0 ? ' (ports read from sysfs instead)' : ''}` };
  } else if (list.length === 0) {
    list.reason = {
      code: 'IMU_ERR_PORT_LIST',
      message: 'no serial ports listed (is the device plugged in? without udev, pass the path with --port)',
    };
  }
  return list;
}

/** `p` without its undefined or empty fields, so they do not overwrite what sysfs found. */
function definedFields(p: RawPortInfo): RawPortInfo {
  const out: RawPortInfo = { path: p.path };
  for (const k of ['vendorId', 'productId', 'manufacturer', 'serialNumber'] as const) if (p[k]) out[k] = p[k];
  return out;
}

/** The first Teensy in `ports` (ordered by path for a stable choice), or undefined. */
export function findTeensy(ports: readonly PortInfo[]): PortInfo | undefined {
  return [...ports].filter((p) => p.isTeensy).sort((a, b) => (a.path < b.path ? -1 : a.path > b.path ? 1 : 0))[0];
}

/** The port whose USB serial number is `serialNumber`, or undefined. */
export function findBySerialNumber(ports: readonly PortInfo[], serialNumber: string): PortInfo | undefined {
  return ports.find((p) => p.serialNumber === serialNumber);
}

/** A plain-text table of `ports` (one line each, a header first), or a note when there are none. */
export function formatPortTable(ports: readonly PortInfo[]): string {
  if (ports.length === 0) return '(no serial ports found)';
  const rows = ports.map((p) => [
    p.path,
    p.vendorId !== undefined || p.productId !== undefined ? `${p.vendorId ?? '????'}:${p.productId ?? '????'}` : '-',
    p.serialNumber ?? '-',
    p.manufacturer ?? '-',
    p.isTeensy ? 'teensy' : '',
  ]);
  const header = ['PATH', 'VID:PID', 'SERIAL', 'MANUFACTURER', ''];
  const widths = header.map((h, i) => Math.max(h.length, ...rows.map((r) => r[i].length)));
  return [header, ...rows].map((r) => r.map((c, i) => c.padEnd(widths[i])).join('  ').trimEnd()).join('\n');
}
