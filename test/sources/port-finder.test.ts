import { describe, it, expect } from 'vitest';
import {
  findBySerialNumber,
  findTeensy,
  formatPortTable,
  listPorts,
  normalizeUsbId,
} from '../../server/src/sources/port-finder.js';

const RAW = [
  { path: '/dev/ttyS0' },
  { path: '/dev/ttyACM1', vendorId: '16C0', productId: '0483', serialNumber: '5551230', manufacturer: 'Teensyduino' },
  { path: '/dev/ttyUSB0', vendorId: '0403', productId: '6001', serialNumber: 'A10KXYZ', manufacturer: 'FTDI' },
  { path: '/dev/ttyACM0', vendorId: '0x16c0', productId: '0x0483', serialNumber: '777' },
  { path: '/dev/ttyACM2', vendorId: '16c0', productId: '0486' }, // Teensy in RawHID mode: not serial
];

describe('port finder', () => {
  it('normalises USB ids and recognises a Teensy by VID/PID, case-insensitive', async () => {
    expect(normalizeUsbId('0x16C0')).toBe('16c0');
    expect(normalizeUsbId('483')).toBe('0483');
    expect(normalizeUsbId('zz')).toBeUndefined();
    const ports = await listPorts(async () => RAW);
    expect(ports.reason).toBeUndefined();
    expect(ports.map((p) => p.isTeensy)).toEqual([false, true, false, true, false]);
    expect(findTeensy(ports)?.path).toBe('/dev/ttyACM0'); // stable: lowest path
    expect(findTeensy(ports.filter((p) => p.path !== '/dev/ttyACM0'))?.serialNumber).toBe('5551230');
    expect(findTeensy(ports.filter((p) => !p.isTeensy))).toBeUndefined();
    expect(findBySerialNumber(ports, 'A10KXYZ')?.path).toBe('/dev/ttyUSB0');
  });

  it('turns a failing or empty lister into an empty list with IMU_ERR_PORT_LIST', async () => {
    const failed = await listPorts(async () => {
      throw new Error('udevadm: not found');
    });
    expect(failed.length).toBe(0);
    expect(failed.reason?.code).toBe('IMU_ERR_PORT_LIST');
    expect(failed.reason?.message).toContain('udevadm');
    const empty = await listPorts(async () => []);
    expect(empty.reason?.code).toBe('IMU_ERR_PORT_LIST');
    const junk = await listPorts(async () => [{ path: '' }, null as unknown as { path: string }]);
    expect(junk.length).toBe(0);
  });

  it('formats a table with one row per port', async () => {
    const table = formatPortTable(await listPorts(async () => RAW));
    const lines = table.split('\n');
    expect(lines).toHaveLength(RAW.length + 1);
    expect(lines[0]).toMatch(/^PATH\s+VID:PID\s+SERIAL\s+MANUFACTURER/);
    expect(lines[2]).toMatch(/^\/dev\/ttyACM1\s+16c0:0483\s+5551230\s+Teensyduino\s+teensy$/);
    expect(lines[1]).toMatch(/^\/dev\/ttyS0\s+-\s+-\s+-$/);
    expect(formatPortTable([])).toBe('(no serial ports found)');
  });

  it('lists the real ports of this machine without throwing', async () => {
    const ports = await listPorts();
    expect(Array.isArray(ports)).toBe(true);
    for (const p of ports) expect(typeof p.path).toBe('string');
    if (ports.length === 0) expect(ports.reason?.code).toBe('IMU_ERR_PORT_LIST');
  });
});
