/** The running bridge: HTTP server + WebSocket hub + pipeline for one source. */
import type { ImuErrorCode } from '../errors.js';
import type { ByteSource } from '../sources/byte-source.js';
import { Pipeline, type PipelineOptions } from '../pipeline/pipeline.js';
import type { OrientationOutput } from '../pipeline/orientation-output.js';
import { startHttpServer, type HttpServerHandle } from './http-server.js';
import type { LogLevel } from '../contract/ws-messages.js';
import { WsHub, type WsHubOptions } from './ws-hub.js';
import { vrLinkBody, vrViewUrls } from './vr-link.js';
import { CourseWsServer, type CourseWsOptions } from '../outputs/course-ws.js';

/** URL prefix of `--course-dir`. */
export const COURSE_PREFIX = '/course/';

/** Options of {@link startBridge}. */
export interface BridgeOptions extends Omit<PipelineOptions, 'log'> {
  source: ByteSource;
  /** Listen address; default 127.0.0.1. */
  host?: string;
  /** HTTP port; default 8080, 0 = any free port. */
  port?: number;
  /** Page folder; default the package's web/. */
  webDir?: string;
  /** Extra WebSocket origins. */
  allowOrigins?: string[];
  /** Hub tuning (tests, benchmarks). */
  hub?: Omit<WsHubOptions, 'allowOrigins'>;
  /** Consumers of the main orientation beyond the page (opentrack, SlimeVR); closed with the bridge. */
  outputs?: OrientationOutput[];
  /** A student's course folder, served at `/course/` (`--course-dir`). */
  courseDir?: string;
  /** The course-compatible WebSocket endpoint (`--course-ws`): port, rate, mode. */
  course?: Partial<Pick<CourseWsOptions, 'port' | 'rateHz' | 'mode'>>;
  /** Server log; default none. */
  log?: (level: LogLevel, message: string, code?: ImuErrorCode) => void;
}

/** A running bridge. */
export interface Bridge {
  http: HttpServerHandle;
  hub: WsHub;
  pipeline: Pipeline;
  /** Page URL, `http://HOST:PORT/` (with `?token=…` on a non-loopback bind). */
  url: string;
  /** The course endpoint, when asked for. */
  courseWs: CourseWsServer | null;
  /** Where `--course-dir` is served, `http://HOST:PORT/course/`, or null. */
  courseUrl: string | null;
  /** Stops source, recording (flushed), clients and server. Idempotent. */
  close(): Promise<void>;
}

/** Starts everything; rejects with `IMU_ERR_BAD_OPTION` when the port cannot be bound. */
export async function startBridge(o: BridgeOptions): Promise<Bridge> {
  const log = o.log ?? (() => undefined);
  const { source, host, port, webDir, allowOrigins, hub: hubOptions, log: _log, outputs, courseDir, course, ...pipelineOptions } = o;
  const pipeline = new Pipeline(source, { ...pipelineOptions, log });
  for (const output of outputs ?? []) pipeline.addOutput(output);
  // The course endpoint first: the course pages' CSP must name its port.
  let courseWs: CourseWsServer | null = null;
  if (course !== undefined) {
    courseWs = await CourseWsServer.start(course, { stream: () => pipeline.stream, flat: () => pipeline.bank.flatAngles(), log });
  }
  const csp = { inlineStyle: true, connect: courseWs === null ? [] : [`ws://localhost:${courseWs.port}`, `ws://127.0.0.1:${courseWs.port}`] };
  const extraMounts = courseDir !== undefined ? [{ prefix: COURSE_PREFIX, dir: courseDir, csp }] : [];
  let http: HttpServerHandle;
  try {
    http = await startHttpServer({
      host,
      port,
      webDir,
      // The VR view's address for a phone (empty on a loopback bind); the page shows it as a QR code.
      jsonRoutes: { '/api/vr-link': (h) => vrLinkBody(vrViewUrls(h.host, h.port, h.accessToken === null ? {} : { token: h.accessToken })) },
      extraMounts,
    });
  } catch (err) {
    await courseWs?.close();
    throw err;
  }
  const courseUrl = courseDir !== undefined ? `${http.origin}${COURSE_PREFIX}` : null;
  if (courseWs !== null) {
    courseWs.setPageOrigins([...http.hostNames.map((h) => `http://${h}`), ...(allowOrigins ?? [])], courseUrl);
    const ws = courseWs;
    pipeline.addOutput(ws);
    pipeline.addLineListener((line) => ws.relay(line));
  }
  const hub = new WsHub(
    http,
    {
      hello: () => pipeline.hello(),
      command: (c) => pipeline.command(c),
      log,
    },
    { ...hubOptions, allowOrigins: allowOrigins ?? [] },
  );
  pipeline.start(hub);
  let closing: Promise<void> | null = null;
  return {
    http,
    hub,
    pipeline,
    url: `${http.origin}/${http.accessToken === null ? '' : `?token=${http.accessToken}`}`,
    courseWs,
    courseUrl,
    close: () =>
      (closing ??= (async () => {
        await pipeline.stop();
        await hub.close();
        await http.close();
      })()),
  };
}
