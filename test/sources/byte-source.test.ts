import { describe, expect, it } from 'vitest';
import { deviceIdOf } from '../../server/src/sources/byte-source.js';
import { ReplaySource } from '../../server/src/sources/replay-source.js';
import { SerialSource } from '../../server/src/sources/serial-source.js';
import { SyntheticSource } from '../../server/src/sources/synthetic-source.js';

describe('deviceIdOf', () => {
  it('names a device by its USB serial number wherever it is plugged, else by its port, file or simulation', () => {
    expect(deviceIdOf({ kind: 'serial', name: 'ttyACM0', path: '/dev/ttyACM0', serialNumber: '4242' })).toBe('usb:4242');
    expect(deviceIdOf({ kind: 'serial', name: 'ttyACM1', path: '/dev/ttyACM1', serialNumber: '4242' })).toBe('usb:4242');
    expect(deviceIdOf({ kind: 'serial', name: 'ttyS0', path: '/dev/ttyS0' })).toBe('port:/dev/ttyS0');
    expect(deviceIdOf({ kind: 'replay', name: 'a.dump', path: 'rec/a.dump' })).toBe('replay:rec/a.dump');
    expect(deviceIdOf({ kind: 'simulate', name: 'synthetic (seed 1)' })).toBe('simulate:synthetic (seed 1)');
  });

  it('follows from the status of each source', () => {
    expect(deviceIdOf(new ReplaySource({ path: 'data/x.dump' }).status())).toBe('replay:data/x.dump');
    expect(deviceIdOf(new SerialSource({ path: '/dev/ttyACM0' }).status())).toBe('port:/dev/ttyACM0');
    expect(deviceIdOf(new SerialSource({ serialNumber: '99' }).status())).toBe('usb:99');
    expect(deviceIdOf(new SyntheticSource({ seed: 3 }).status())).toMatch(/^simulate:/);
  });
});
