#!/usr/bin/env node
// Prints yaw, pitch and roll (degrees) ten times a second from a recording, a device or the
// simulator, through the same decoder and filter as `imu-bridge serve`.
//   node examples/print-orientation.mjs [DUMP | --port PATH | --simulate] [--seconds N]
// With no argument it replays the bundled demo recording.
import { fileURLToPath } from 'node:url';
import { openTracker } from 'imu-headtrack';

const args = process.argv.slice(2);
const flag = (name) => {
  const i = args.indexOf(name);
  return i >= 0 ? args.splice(i, 2)[1] : undefined;
};
const seconds = Number(flag('--seconds') ?? 'Infinity');
const port = flag('--port');
const simulate = args.includes('--simulate');
const replay = args.find((a) => !a.startsWith('--')) ?? fileURLToPath(new URL('../data/replay/broad-02-synth.dump', import.meta.url));

const tracker = openTracker(port ? { port } : simulate ? { simulate: true } : { replay });
tracker.on('log', ({ level, message }) => console.error(`${level}: ${message}`));
let last = 0;
tracker.on('orientation', ({ seq, hostMs, eulerDeg: { yaw, pitch, roll } }) => {
  if (hostMs - last < 100) return;
  last = hostMs;
  console.log(`seq ${String(seq).padStart(5)}  yaw ${yaw.toFixed(1).padStart(7)}  pitch ${pitch.toFixed(1).padStart(6)}  roll ${roll.toFixed(1).padStart(7)}`);
});
tracker.on('end', () => void tracker.close());
const stop = () => void tracker.close().then(() => process.exit(0));
process.on('SIGINT', stop);
if (Number.isFinite(seconds)) setTimeout(stop, seconds * 1000);
