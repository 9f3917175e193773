/** What is known about a serial port: the raw lister entry and its normalised form (port-finder.ts). */

/** A serial port as seen on the USB bus. Ids are lower-case hex without `0x`. */
export interface PortInfo {
  path: string;
  vendorId?: string;
  productId?: string;
  manufacturer?: string;
  serialNumber?: string;
  isTeensy: boolean;
}

/**
 * What a port lister reports for one port (the shape of `SerialPort.list()` entries). Per platform
 * (`@serialport/bindings-cpp`): Linux from udev (`/dev/ttyACM0`, ids lower-case); macOS from IOKit
 * (`/dev/tty.usbmodem…`, ids `%04x`); Windows from SetupAPI (`COM3`, ids upper-case cut from the
 * `pnpId` `USB\VID_16C0&PID_0483\<serial>`, the serial number from the registry or that `pnpId`).
 */
export interface RawPortInfo {
  path: string;
  vendorId?: string;
  productId?: string;
  manufacturer?: string;
  serialNumber?: string;
  /** Windows plug-and-play id. */
  pnpId?: string;
}
