/**
 * A bridge in its own process for benchmarks and the soak test, so measuring clients and the
 * device writer do not share its event loop. Args: `serial PATH` or `synthetic RATE_HZ`.
 * Prints `URL <url>` when listening; stops on SIGTERM; answers `mem` on stdin with
 * `MEM <rss> <counters> <reconnects> <clients> <heapUsed>` (after a GC when --expose-gc).
 */
import { startBridge } from '../../server/src/server/bridge.js';
import { SerialSource } from '../../server/src/sources/serial-source.js';
import { SyntheticSource } from '../../server/src/sources/synthetic-source.js';
import { mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

const [kind, arg] = process.argv.slice(2);
const source = kind === 'serial' ? new SerialSource({ path: arg, silenceTimeoutMs: 1000, reconnect: { initialMs: 50, maxMs: 200 } }) : new SyntheticSource({ rateHz: Number(arg) });
const bridge = await startBridge({
  source,
  port: 0,
  recordDir: mkdtempSync(join(tmpdir(), 'imu-bench-rec-')),
  // The 100-client test and benchmark run beyond the default cap of 16 on purpose.
  hub: { maxClients: 1000 },
  log: (level, message) => {
    if (level === 'error') process.stderr.write(`${level} ${message}\n`);
  },
});
process.stdout.write(`URL ${bridge.url}\n`);
process.stdin.setEncoding('utf8');
process.stdin.on('data', (d: string) => {
  if (d.includes('mem')) {
    global.gc?.();
    const st = bridge.pipeline.status();
    const m = process.memoryUsage();
    process.stdout.write(`MEM ${m.rss} ${JSON.stringify(st.counters)} ${st.source.reconnects} ${st.clients} ${m.heapUsed}\n`);
  }
});
process.on('SIGTERM', () => {
  void bridge.close().then(() => process.exit(0));
});
