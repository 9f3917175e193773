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

/** What a port lister reports for one port (the shape of `SerialPort.list()` entries). */
export interface RawPortInfo {
  path: string;
  vendorId?: string;
  productId?: string;
  manufacturer?: string;
  serialNumber?: string;
}
