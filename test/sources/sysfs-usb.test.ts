import { mkdirSync, mkdtempSync, rmSync, symlinkSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterEach, describe, expect, it } from 'vitest';
import { findTeensy, listPorts } from '../../server/src/sources/port-finder.js';
import { listSysfsAcmPorts, sysfsPortInfo } from '../../server/src/sources/sysfs-usb.js';

const roots: string[] = [];
afterEach(() => {
  for (const r of roots.splice(0)) rmSync(r, { recursive: true, force: true });
});

/** A fake /sys with a Teensy on ttyACM0 (laid out as the kernel does) and a non-USB ttyS0. */
function fakeSysfs(): string {
  const root = mkdtempSync(join(tmpdir(), 'imu-sysfs-'));
  roots.push(root);
  const usbDev = join(root, 'devices', 'pci0000:00', 'usb1', '1-2');
  const usbIf = join(usbDev, '1-2:1.0');
  mkdirSync(join(usbIf, 'tty', 'ttyACM0'), { recursive: true });
  writeFileSync(join(usbDev, 'idVendor'), '16c0\n');
  writeFileSync(join(usbDev, 'idProduct'), '0483\n');
  writeFileSync(join(usbDev, 'serial'), '4711230\n');
  writeFileSync(join(usbDev, 'manufacturer'), 'Teensyduino\n');
  const platformDev = join(root, 'devices', 'platform', 'serial8250');
  mkdirSync(platformDev, { recursive: true });
  mkdirSync(join(root, 'class', 'tty', 'ttyACM0'), { recursive: true });
  mkdirSync(join(root, 'class', 'tty', 'ttyS0'), { recursive: true });
  symlinkSync(usbIf, join(root, 'class', 'tty', 'ttyACM0', 'device'));
  symlinkSync(platformDev, join(root, 'class', 'tty', 'ttyS0', 'device'));
  return root;
}

describe('sysfs-usb', () => {
  it('reads the USB descriptors of a CDC-ACM tty', () => {
    const sys = fakeSysfs();
    expect(sysfsPortInfo('/dev/ttyACM0', sys)).toEqual({
      path: '/dev/ttyACM0',
      vendorId: '16c0',
      productId: '0483',
      serialNumber: '4711230',
      manufacturer: 'Teensyduino',
    });
  });

  it('gives the bare path for a non-USB or unknown tty', () => {
    const sys = fakeSysfs();
    expect(sysfsPortInfo('/dev/ttyS0', sys)).toEqual({ path: '/dev/ttyS0' });
    expect(sysfsPortInfo('/dev/ttyUSB9', sys)).toEqual({ path: '/dev/ttyUSB9' });
  });

  it('lists only the ACM ports, and nothing for a missing tree', () => {
    const sys = fakeSysfs();
    expect(listSysfsAcmPorts(sys, '/dev').map((p) => p.path)).toEqual(['/dev/ttyACM0']);
    expect(listSysfsAcmPorts(join(sys, 'nope'))).toEqual([]);
  });

  it('lets listPorts find a Teensy when udev gives no ids', async () => {
    const sys = fakeSysfs();
    const bare = await listPorts(async () => [{ path: '/dev/ttyACM0' }, { path: '/dev/ttyS0' }], { sysRoot: sys, devRoot: '/dev' });
    expect(findTeensy(bare)?.serialNumber).toBe('4711230');
    expect(bare.reason).toBeUndefined();
  });

  it('falls back to sysfs when the lister fails or sees nothing', async () => {
    const sys = fakeSysfs();
    const failed = await listPorts(async () => Promise.reject(new Error('udevadm: not found')), { sysRoot: sys, devRoot: '/dev' });
    expect(findTeensy(failed)?.path).toBe('/dev/ttyACM0');
    expect(failed.reason?.code).toBe('IMU_ERR_PORT_LIST');
    expect(failed.reason?.message).toMatch(/udevadm: not found.*sysfs/);
    const empty = await listPorts(async () => [], { sysRoot: sys, devRoot: '/dev' });
    expect(findTeensy(empty)?.isTeensy).toBe(true);
  });
});
