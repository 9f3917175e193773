/**
 * The least a serial→WebSocket bridge can do, as the latency benchmark's yardstick: serialport
 * reads, frames split at 0x00 and COBS-decoded, and one JSON message per sample frame (its seq,
 * time and raw counts) sent to every WebSocket client. No CRC, filters, status or plots.
 * Arg: serial PATH. Prints `URL <url>` when listening, like bridge-child.ts; stops on SIGTERM.
 */
import { createServer } from 'node:http';
import { SerialPort } from 'serialport';
import { WebSocketServer, WebSocket } from 'ws';
import { cobsDecodeInto } from '../../server/src/protocol/cobs.js';
import { FRAME_SAMPLE, SAMPLE_PAYLOAD_LENGTH } from '../../server/src/protocol/frames.js';
import { MAX_WIRE_FRAME } from '../../server/src/protocol/frame-encoder.js';

const path = process.argv[3];
const http = createServer((_req, res) => res.writeHead(404).end());
const wss = new WebSocketServer({ server: http, path: '/ws', perMessageDeflate: false });
const held = Buffer.alloc(MAX_WIRE_FRAME);
let heldLen = 0;
const packet = Buffer.alloc(MAX_WIRE_FRAME);

function frame(src: Uint8Array, start: number, end: number): void {
  const n = cobsDecodeInto(src, packet, start, end);
  if (n !== SAMPLE_PAYLOAD_LENGTH + 2 || packet[0] !== FRAME_SAMPLE) return;
  const i16 = (o: number): number => packet.readInt16LE(o);
  const msg = JSON.stringify({
    type: 'orientation',
    seq: packet.readUInt16LE(2),
    t_us: packet.readUInt32LE(4),
    acc: [i16(8), i16(10), i16(12)],
    gyr: [i16(14), i16(16), i16(18)],
    mag: [i16(20), i16(22), i16(24)],
  });
  for (const c of wss.clients) if (c.readyState === WebSocket.OPEN) c.send(msg);
}

const port = new SerialPort({ path, baudRate: 115200 });
port.on('data', (chunk: Buffer) => {
  let s = 0;
  for (let z = chunk.indexOf(0); z >= 0; z = chunk.indexOf(0, s)) {
    if (heldLen > 0) {
      chunk.copy(held, heldLen, s, z);
      const len = heldLen + z - s;
      heldLen = 0;
      if (len <= MAX_WIRE_FRAME) frame(held, 0, len);
    } else if (z > s) frame(chunk, s, z);
    s = z + 1;
  }
  const rest = chunk.length - s;
  if (rest > 0 && heldLen + rest <= MAX_WIRE_FRAME) heldLen += chunk.copy(held, heldLen, s);
  else if (rest > 0) heldLen = 0;
});
port.on('error', (err) => process.stderr.write(`bare bridge: ${err.message}\n`));
http.listen(0, '127.0.0.1', () => {
  const a = http.address();
  process.stdout.write(`URL http://127.0.0.1:${typeof a === 'object' && a ? a.port : 0}/\n`);
});
process.on('SIGTERM', () => {
  port.close(() => http.close(() => process.exit(0)));
  setTimeout(() => process.exit(0), 500).unref();
});
