/**
 * A SlimeVR server's tracker side, written from SlimeVR-Server's sources
 * (`server/core/src/main/java/dev/slimevr/tracking/trackers/udp/`: UDPProtocolParser.kt,
 * UDPPacket.kt, TrackersUDPServer.kt), not from our sender: big-endian `id:i32 · number:i64 · body`;
 * a packet whose number is neither 0 nor above the connection's last is dropped as out of order;
 * a handshake gets the 64-byte buffer `3 · "Hey OVR =D 5" · zeros`; a sensor info gets
 * `15:i32 · sensorId:u8 · status:u8`; every 500 ms each connection gets a heartbeat (id 1,
 * number 0) and a ping (id 10, number 0, random id) whose pong must echo the id.
 */
import { createSocket, type RemoteInfo, type Socket } from 'node:dgram';
import type { AddressInfo } from 'node:net';

export interface FakeHandshake {
  boardType: number;
  imuType: number;
  mcuType: number;
  protocolVersion: number;
  firmware: string;
  mac: string;
}

export interface FakeSensorInfo {
  sensorId: number;
  status: number;
  imuType: number;
  position: number;
  dataType: number;
}

export interface FakeRotation {
  sensorId: number;
  dataType: number;
  /** As received, `[w, x, y, z]` in the tracker's z-up world. */
  q: [number, number, number, number];
}

/** What the fake server saw. */
export interface FakeSlimeVrServer {
  port: number;
  handshakes: FakeHandshake[];
  sensors: FakeSensorInfo[];
  rotations: FakeRotation[];
  pongsOk: number;
  pongsWrong: number;
  outOfOrder: number;
  /** Stop answering (as a server that was closed), keep the socket. */
  mute(on: boolean): void;
  close(): Promise<void>;
}

function readHandshake(b: Buffer, o: number): FakeHandshake {
  // UDPPacket3Handshake.readData: each field only when enough bytes remain.
  const remaining = (): number => b.length - o;
  const int = (): number => {
    const v = b.readInt32BE(o);
    o += 4;
    return v;
  };
  const h: FakeHandshake = { boardType: 0, imuType: 0, mcuType: 0, protocolVersion: 0, firmware: '', mac: '' };
  if (remaining() > 3) h.boardType = int();
  if (remaining() > 3) h.imuType = int();
  if (remaining() > 3) h.mcuType = int();
  if (remaining() > 11) o += 12;
  if (remaining() > 3) h.protocolVersion = int();
  let len = 0;
  if (remaining() > 0) len = b[o++]!;
  let fw = '';
  while (len-- > 0 && o < b.length) {
    const c = b[o++]!;
    if (c === 0) break;
    fw += String.fromCharCode(c);
  }
  h.firmware = fw;
  if (remaining() >= 6) h.mac = [...b.subarray(o, o + 6)].map((x) => x.toString(16).padStart(2, '0').toUpperCase()).join(':');
  return h;
}

export async function startFakeSlimeVrServer(): Promise<FakeSlimeVrServer> {
  const socket: Socket = createSocket('udp4');
  const state: FakeSlimeVrServer = {
    port: 0, handshakes: [], sensors: [], rotations: [], pongsOk: 0, pongsWrong: 0, outOfOrder: 0,
    mute: (on) => {
      muted = on;
    },
    close: () => new Promise<void>((r) => {
      clearInterval(keepup);
      socket.close(() => r());
    }),
  };
  let muted = false;
  const connections = new Map<string, { rinfo: RemoteInfo; lastNumber: bigint; pingId: number }>();
  const key = (r: RemoteInfo): string => `${r.address}:${r.port}`;
  const reply = (b: Buffer, r: RemoteInfo): void => {
    if (!muted) socket.send(b, r.port, r.address);
  };

  socket.on('message', (b, rinfo) => {
    if (muted || b.length < 12) return;
    const id = b.readInt32BE(0);
    const number = b.readBigInt64BE(4);
    let conn = connections.get(key(rinfo));
    if (conn !== undefined) {
      if (!(number === 0n || number > conn.lastNumber)) {
        state.outOfOrder++;
        return;
      }
      conn.lastNumber = number;
    }
    const body = 12;
    switch (id) {
      case 3: {
        state.handshakes.push(readHandshake(b, body));
        conn ??= { rinfo, lastNumber: number, pingId: 0 };
        connections.set(key(rinfo), conn);
        const resp = Buffer.alloc(64);
        resp[0] = 3;
        resp.write('Hey OVR =D 5', 1, 'ascii');
        reply(resp, rinfo);
        break;
      }
      case 15: {
        if (conn === undefined) return;
        const info: FakeSensorInfo = { sensorId: b[body]!, status: b[body + 1]!, imuType: b.length > body + 2 ? b[body + 2]! : 0, position: b.length > body + 6 ? b[body + 6]! : 0, dataType: b.length > body + 7 ? b[body + 7]! : 0 };
        state.sensors.push(info);
        const ack = Buffer.alloc(6);
        ack.writeInt32BE(15, 0);
        ack[4] = info.sensorId;
        ack[5] = info.status;
        reply(ack, rinfo);
        break;
      }
      case 17: {
        if (conn === undefined) return;
        const x = b.readFloatBE(body + 2), y = b.readFloatBE(body + 6), z = b.readFloatBE(body + 10), w = b.readFloatBE(body + 14);
        state.rotations.push({ sensorId: b[body]!, dataType: b[body + 1]!, q: [w, x, y, z] });
        break;
      }
      case 10: {
        if (conn === undefined) return;
        if (b.readInt32BE(body) === conn.pingId) state.pongsOk++;
        else state.pongsWrong++;
        break;
      }
      default:
        break;
    }
  });
  await new Promise<void>((r) => socket.bind(0, '127.0.0.1', () => r()));
  state.port = (socket.address() as AddressInfo).port;
  const keepup = setInterval(() => {
    for (const c of connections.values()) {
      const hb = Buffer.alloc(12);
      hb.writeInt32BE(1, 0);
      reply(hb, c.rinfo);
      c.pingId = (Math.random() * 0x7fffffff) | 0;
      const ping = Buffer.alloc(16);
      ping.writeInt32BE(10, 0);
      ping.writeInt32BE(c.pingId, 12);
      reply(ping, c.rinfo);
    }
  }, 500);
  return state;
}
