/**
 * Port discovery on each platform, from `SerialPort.list()` outputs as each binding builds them
 * (`@serialport/bindings-cpp`: darwin_list.cpp reads IOKit's dial-in path and `%04x` ids,
 * serialport_win.cpp cuts upper-case VID/PID out of the pnpId and win32-sn-parser.js takes the
 * serial number from it). CI runs Linux only, so these recorded lists are the other platforms' proof.
 */
import { describe, expect, it } from 'vitest';
import { findByPath, findBySerialNumber, findTeensy, listPorts, parsePnpId } from '../../server/src/sources/port-finder.js';

const NO_SYSFS = { sysRoot: '/nonexistent-sys', devRoot: '/nonexistent-dev' };

const WINDOWS = [
  { path: 'COM1', manufacturer: '(Standard port types)', pnpId: 'ACPI\\PNP0501\\0' },
  { path: 'COM4', manufacturer: 'Microsoft', serialNumber: '12345670', pnpId: 'USB\\VID_16C0&PID_0483\\12345670', locationId: 'Port_#0002.Hub_#0001', vendorId: '16C0', productId: '0483' },
  { path: 'COM7', manufacturer: 'FTDI', serialNumber: 'A50285BI', pnpId: 'FTDIBUS\\VID_0403+PID_6001+A50285BIA\\0000', vendorId: '0403', productId: '6001' },
  // A Teensy in "Serial + Keyboard + Mouse + Joystick" mode: composite, Windows' own instance id.
  { path: 'COM9', manufacturer: 'Microsoft', pnpId: 'USB\\VID_16C0&PID_0487&MI_00\\6&2A5C0D6B&0&0000', vendorId: '16C0', productId: '0487' },
];

const MACOS = [
  { path: '/dev/tty.Bluetooth-Incoming-Port' },
  { path: '/dev/tty.usbmodem123456701', manufacturer: 'Teensyduino', serialNumber: '12345670', locationId: '14100000', vendorId: '16c0', productId: '0483' },
  { path: '/dev/tty.usbserial-A50285BI', manufacturer: 'FTDI', serialNumber: 'A50285BI', locationId: '14200000', vendorId: '0403', productId: '6001' },
];

describe('parsePnpId', () => {
  it('reads VID, PID and a real serial number, not Windows’ made-up instance id', () => {
    expect(parsePnpId('USB\\VID_16C0&PID_0483\\12345670')).toEqual({ vendorId: '16C0', productId: '0483', serialNumber: '12345670' });
    expect(parsePnpId('USB\\VID_16C0&PID_0487&MI_00\\6&2A5C0D6B&0&0000')).toEqual({ vendorId: '16C0', productId: '0487' });
    expect(parsePnpId('ACPI\\PNP0501\\0')).toEqual({});
    expect(parsePnpId(undefined)).toEqual({});
  });
});

describe('listPorts per platform', () => {
  it('Windows: finds the Teensy on its COM port with its serial number', async () => {
    const ports = await listPorts(async () => WINDOWS, NO_SYSFS, 'win32');
    expect(ports.reason).toBeUndefined();
    expect(findTeensy(ports)).toMatchObject({ path: 'COM4', vendorId: '16c0', productId: '0483', serialNumber: '12345670' });
    expect(ports.filter((p) => p.isTeensy).map((p) => p.path)).toEqual(['COM4']);
    expect(findBySerialNumber(ports, '12345670')?.path).toBe('COM4');
  });

  it('Windows: ids only in the pnpId still identify the Teensy', async () => {
    const ports = await listPorts(async () => [{ path: 'COM5', pnpId: 'USB\\VID_16C0&PID_0483\\9876540' }], NO_SYSFS, 'win32');
    expect(findTeensy(ports)).toMatchObject({ path: 'COM5', serialNumber: '9876540' });
  });

  it('macOS: finds the Teensy at /dev/tty.usbmodem… by VID/PID', async () => {
    const ports = await listPorts(async () => MACOS, NO_SYSFS, 'darwin');
    expect(findTeensy(ports)).toMatchObject({ path: '/dev/tty.usbmodem123456701', serialNumber: '12345670', manufacturer: 'Teensyduino' });
  });

  it('gives a platform-specific hint when nothing is listed, and never reads sysfs off Linux', async () => {
    const win = await listPorts(async () => [], { sysRoot: '/sys', devRoot: '/dev' }, 'win32');
    expect(win).toHaveLength(0);
    expect(win.reason?.message).toMatch(/Device Manager/);
    const mac = await listPorts(async () => {
      throw new Error('IOKit failure');
    }, { sysRoot: '/sys', devRoot: '/dev' }, 'darwin');
    expect(mac).toHaveLength(0);
    expect(mac.reason).toMatchObject({ code: 'IMU_ERR_PORT_LIST', message: expect.stringContaining('IOKit failure') });
    const linux = await listPorts(async () => [], NO_SYSFS, 'linux');
    expect(linux.reason?.message).toMatch(/udev/);
  });
});

describe('findByPath per platform', () => {
  it('Windows: COM names compare case-insensitively, the \\\\.\\ device form included', async () => {
    const ports = await listPorts(async () => WINDOWS, NO_SYSFS, 'win32');
    expect(findByPath(ports, 'com4', 'win32')?.serialNumber).toBe('12345670');
    expect(findByPath(ports, '\\\\.\\COM4', 'win32')?.serialNumber).toBe('12345670');
    expect(findByPath(ports, 'COM40', 'win32')).toBeUndefined();
  });

  it('macOS: the callout /dev/cu.* node users open is the listed /dev/tty.* device', async () => {
    const ports = await listPorts(async () => MACOS, NO_SYSFS, 'darwin');
    expect(findByPath(ports, '/dev/cu.usbmodem123456701', 'darwin')?.serialNumber).toBe('12345670');
    expect(findByPath(ports, '/dev/tty.usbmodem123456701', 'darwin')?.serialNumber).toBe('12345670');
    expect(findByPath(ports, '/dev/cu.usbmodem999', 'darwin')).toBeUndefined();
  });

  it('Linux: paths compare exactly', () => {
    expect(findByPath([{ path: '/dev/ttyACM0', isTeensy: true, serialNumber: '1' }], '/dev/ttyacm0', 'linux')).toBeUndefined();
  });
});
