/** A WebSocket client for the reliability tests: keeps every message with its arrival time and waits for conditions. */
import { WebSocket } from 'ws';
import { onTestFinished } from 'vitest';

/** A parsed server message with its arrival time. */
export interface Received {
  /** `Date.now()` when it arrived, ms. */
  at: number;
  msg: Record<string, unknown> & { type: string };
}

/** The `status.source` part the tests look at. */
export interface SourcePart {
  state: string;
  error?: { code: string; message: string };
  reconnects: number;
}

/** A connected client. */
/** An orientation message. */
export type OrientationMsg = Record<string, unknown> & { seq: number; q: unknown[] };
/** A status message. */
export type StatusMsg = Record<string, unknown> & { source: SourcePart; counters: Record<string, number> };

export interface WsProbe {
  ws: WebSocket;
  messages: Received[];
  /** Orientation messages only. */
  orientations(): OrientationMsg[];
  /** The newest status message, or null. */
  lastStatus(): StatusMsg | null;
  /** Resolves once `pred` holds for a message arriving from now on (or already for the newest one). */
  waitFor(pred: (m: Received['msg']) => boolean, what: string, timeoutMs?: number): Promise<Received['msg']>;
  /** Sends a command and resolves with its reply. */
  command(cmd: string, args?: object): Promise<Record<string, unknown>>;
  close(): void;
}

/** Connects (with the page's origin) and resolves after `hello`; closed at the end of the test. */
export async function connectProbe(wsUrl: string, origin: string): Promise<WsProbe> {
  const ws = new WebSocket(wsUrl, { origin, perMessageDeflate: false });
  const messages: Received[] = [];
  const waiters = new Set<(m: Received['msg']) => void>();
  let nextId = 1;
  ws.on('message', (d) => {
    const r: Received = { at: Date.now(), msg: JSON.parse(String(d)) as Received['msg'] };
    messages.push(r);
    for (const w of [...waiters]) w(r.msg);
  });
  const probe: WsProbe = {
    ws,
    messages,
    orientations: () => messages.filter((m) => m.msg.type === 'orientation').map((m) => m.msg as unknown as OrientationMsg),
    lastStatus() {
      for (let i = messages.length - 1; i >= 0; i--) {
        const m = messages[i].msg;
        if (m.type === 'status') return m as unknown as StatusMsg;
      }
      return null;
    },
    waitFor(pred, what, timeoutMs = 8000) {
      const newest = messages.at(-1)?.msg;
      if (newest !== undefined && pred(newest)) return Promise.resolve(newest);
      return new Promise((res, rej) => {
        const timer = setTimeout(() => {
          waiters.delete(w);
          rej(new Error(`timed out after ${timeoutMs} ms waiting for ${what}; last status: ${JSON.stringify(probe.lastStatus()?.source)}`));
        }, timeoutMs);
        const w = (m: Received['msg']): void => {
          if (!pred(m)) return;
          clearTimeout(timer);
          waiters.delete(w);
          res(m);
        };
        waiters.add(w);
      });
    },
    command(cmd, args) {
      const id = nextId++;
      const reply = probe.waitFor((m) => m.type === 'reply' && m.id === id, `reply to ${cmd}`);
      ws.send(JSON.stringify({ type: 'cmd', id, cmd, ...(args ? { args } : {}) }));
      return reply;
    },
    close: () => ws.terminate(),
  };
  onTestFinished(() => probe.close());
  await new Promise<void>((res, rej) => {
    ws.once('error', rej);
    ws.once('message', () => res());
  });
  return probe;
}

/** True for a status message whose source is in `state`. */
export function sourceIs(state: string): (m: Received['msg']) => boolean {
  return (m) => m.type === 'status' && (m.source as SourcePart).state === state;
}

/** True when every number anywhere in `v` (a parsed message, nested arrays and objects) is finite. */
export function allFinite(v: unknown): boolean {
  if (typeof v === 'number') return Number.isFinite(v);
  if (Array.isArray(v)) return v.every(allFinite);
  if (typeof v === 'object' && v !== null) return Object.values(v).every(allFinite);
  return true;
}
