/** Port choice and the advice for a missing, foreign or forbidden port, per platform. */
import { describe, expect, it } from 'vitest';
import { choosePort, openFailureAdvice, permissionAdvice } from '../../server/src/doctor/port-checks.js';
import type { PortList } from '../../server/src/sources/port-finder.js';

const teensy = { path: '/dev/ttyACM0', vendorId: '16c0', productId: '0483', serialNumber: '1234560', isTeensy: true };
const other = { path: '/dev/ttyUSB0', vendorId: '0403', productId: '6001', isTeensy: false };

describe('choosePort', () => {
  it('takes the Teensy and names it', () => {
    const c = choosePort([other, teensy], undefined, 'linux');
    expect(c.path).toBe('/dev/ttyACM0');
    expect(c.check).toMatchObject({ status: 'pass', figure: '/dev/ttyACM0 (Teensy, USB 16c0:0483, serial number 1234560)' });
  });

  it('takes a given port, saying what it is', () => {
    expect(choosePort([other], '/dev/ttyUSB0', 'linux').check.figure).toContain('not a Teensy in Serial mode');
    expect(choosePort([], '/tmp/pty', 'linux').check.figure).toContain('not in the port list');
  });

  it('fails without a Teensy, listing what there is and what to check', () => {
    const c = choosePort([other], undefined, 'win32');
    expect(c.path).toBeNull();
    expect(c.check.status).toBe('fail');
    expect(c.check.figure).toContain('no Teensy (USB 16c0:0483) among /dev/ttyUSB0 (0403:6001)');
    expect(c.check.advice).toContain('Device Manager');
    const none: PortList = Object.assign([], { reason: { code: 'IMU_ERR_PORT_LIST' as const, message: 'no serial ports listed' } });
    expect(choosePort(none, undefined, 'linux').check.figure).toContain('no serial ports listed');
  });

  it('tells a Teensy in another USB mode to switch to Serial', () => {
    const c = choosePort([{ path: '/dev/hidraw0', vendorId: '16c0', productId: '0487', isTeensy: false }], undefined, 'linux');
    expect(c.check.status).toBe('fail');
    expect(c.check.advice).toContain('USB Type → "Serial"');
  });
});

describe('permission and open advice', () => {
  it('names the dialout group and the udev rule on Linux, the serial monitor on Windows', () => {
    expect(permissionAdvice('linux')).toContain('sudo usermod -aG dialout $USER');
    expect(permissionAdvice('linux')).toContain('16c0:0483');
    expect(permissionAdvice('linux')).toContain('00-teensy.rules');
    expect(permissionAdvice('darwin')).toContain('/dev/cu.usbmodem');
    expect(permissionAdvice('win32')).toContain('one owner');
  });

  it('reads the open error', () => {
    expect(openFailureAdvice('cannot open /dev/ttyACM0: permission denied', 'linux')).toContain('dialout');
    expect(openFailureAdvice('Error Resource temporarily unavailable Cannot lock port', 'linux')).toContain('ModemManager');
    expect(openFailureAdvice('No such file or directory', 'linux')).toContain('charge-only cable');
  });
});
