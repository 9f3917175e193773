/**
 * A course board on a real pty: runs a {@link CourseFirmwareCore} against the wall clock and speaks
 * through the device end of a socat pair (the bridge opens the other end as its serial port).
 * Like the Teensy's USB serial, output the host does not take is dropped (the core gives up on a
 * full endpoint instead of blocking the sketch), and input is read one character per loop pass.
 */
import { SerialPort } from 'serialport';
import type { CourseFirmwareCore } from './course-firmware.js';

/** Options of {@link CourseBoardPty.open}. */
export interface CourseBoardPtyOptions {
  /** Wall clock, ms; default performance.now. */
  now?: () => number;
  /** How often the firmware is advanced, ms; default 5. */
  tickMs?: number;
  /** Unsent output beyond this is dropped, bytes; default 4096 (the Teensy's transmit buffers). */
  maxQueuedBytes?: number;
}

/** A running emulated board. */
export class CourseBoardPty {
  /** Every byte the host sent, in order. */
  readonly received: number[] = [];
  /** Everything printed (sent or dropped), for assertions. */
  printed = '';
  /** Bytes dropped because the host did not read. */
  dropped = 0;
  private timer: NodeJS.Timeout | null = null;
  private last: number;

  private constructor(
    readonly firmware: CourseFirmwareCore,
    private readonly port: SerialPort,
    private readonly o: Required<CourseBoardPtyOptions>,
  ) {
    this.last = o.now();
    port.on('data', (d: Buffer) => {
      for (const b of d) this.received.push(b);
      firmware.receive(d);
    });
    // An unplugged pty errors; the board is simply gone then.
    port.on('error', () => this.stopTimer());
    port.on('close', () => this.stopTimer());
    this.timer = setInterval(() => this.tick(), o.tickMs);
  }

  /** Powers the board up on the device end `path` of a pty pair. */
  static async open(path: string, firmware: CourseFirmwareCore, options: CourseBoardPtyOptions = {}): Promise<CourseBoardPty> {
    const o: Required<CourseBoardPtyOptions> = { now: () => performance.now(), tickMs: 5, maxQueuedBytes: 4096, ...options };
    const port = new SerialPort({ path, baudRate: 115200, autoOpen: false });
    await new Promise<void>((res, rej) => port.open((err) => (err ? rej(err) : res())));
    return new CourseBoardPty(firmware, port, o);
  }

  /** The host's bytes as text. */
  get receivedText(): string {
    return Buffer.from(this.received).toString('latin1');
  }

  /**
   * The host's bytes the course firmwares act on (`'0'`–`'5'`, `r`, `b`), in order. Both sketches
   * read every byte and ignore the others, such as the binary protocol's REQUEST_INFO frame the
   * bridge sends on every open (`04 10 c1 f3 00`: none of these characters).
   */
  get receivedKeys(): string {
    return this.receivedText.replace(/[^0-5rb]/g, '');
  }

  /** Powers the board off (closes its end). Idempotent. */
  async close(): Promise<void> {
    this.stopTimer();
    if (!this.port.isOpen) return;
    await new Promise<void>((res) => this.port.close(() => res()));
  }

  private tick(): void {
    const now = this.o.now();
    const text = this.firmware.advance(Math.max(0, Math.round((now - this.last) * 1000)));
    this.last = now;
    if (text === '' || !this.port.isOpen) return;
    this.printed += text;
    if (this.port.writableLength + text.length > this.o.maxQueuedBytes) {
      this.dropped += text.length;
      return;
    }
    this.port.write(Buffer.from(text, 'latin1'));
  }

  private stopTimer(): void {
    if (this.timer !== null) clearInterval(this.timer);
    this.timer = null;
  }
}
