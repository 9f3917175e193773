/**
 * `imu-bridge doctor`'s one piece of I/O: finds and opens the port (serial source, device session
 * and link as `serve` wires them), identifies the firmware, measures the link for a few seconds,
 * guides the user through the poses (prompts on stderr, keys `s` skip and `q` stop), and returns
 * every check. The checks themselves are pure functions in this folder. Waits run on `clock`.
 */
import { accessSync, constants as fsConstants } from 'node:fs';
import { systemClock, type Clock, type TimerHandle } from '../clock.js';
import { checkOption } from '../errors.js';
import { vec3Norm } from '../math/vec3.js';
import { DeviceLink } from '../pipeline/device-link.js';
import { DeviceSession, type SessionCounters } from '../pipeline/device-session.js';
import { CourseBoardControl } from '../pipeline/course-board-control.js';
import { STATUS_STREAMING, type InfoFrame, type UnknownInfoFrame } from '../protocol/frames.js';
import type { ImuSample } from '../sample.js';
import { listPorts, type PortLister } from '../sources/port-finder.js';
import { SerialSource } from '../sources/serial-source.js';
import type { SourceStatus } from '../sources/byte-source.js';
import { result, worstStatus, type CheckResult, type CheckStatus } from './check-result.js';
import { courseSensorChecks } from './course-checks.js';
import { firmwareChecks, type FirmwareEvidence } from './firmware-checks.js';
import { linkChecks, type LinkMeasurement } from './link-checks.js';
import { choosePort, openFailureAdvice, permissionAdvice } from './port-checks.js';
import { PoseCapture, type RestWindow } from './pose-capture.js';
import { axisAgreementChecks, gravityCheck, gyroBiasCheck, magFieldCheck, POSE_STEPS, stillGravityCheck, turnCheck } from './pose-checks.js';

/** Where the runner talks to the user: prompts and progress (stderr), keys of a terminal. */
interface DoctorIo {
  /** A progress line or prompt. */
  say(text: string): void;
  /** Keys of an interactive terminal; absent: no poses. */
  keys?: {
    setRawMode(raw: boolean): unknown;
    on(event: 'data', f: (data: Buffer) => void): unknown;
    off(event: 'data', f: (data: Buffer) => void): unknown;
    resume(): unknown;
    pause(): unknown;
  };
}

/** Options of {@link runDoctor}. */
interface DoctorOptions {
  /** Port to open; default the first Teensy listed. */
  port?: string;
  /** Length of the link measurement, s; default 5. */
  seconds: number;
  /** Guide through the poses (needs `keys`); default true. */
  poses: boolean;
  /** How long each pose step waits for the board to be still in the new pose, s; default 60. */
  poseTimeoutS: number;
  /** How long to wait for the board's first words (info frame, course lines), s; default 10. */
  identifyTimeoutS: number;
  /** Time after the first info frame before the link is measured, s; default 1. */
  settleS: number;
  /** Time source of every wait; default the system clock. */
  clock: Clock;
  /** Port lister; default `SerialPort.list`. */
  lister?: PortLister;
  platform: NodeJS.Platform;
}

/** Defaults of {@link DoctorOptions}. */
const DEFAULT_DOCTOR_OPTIONS: Readonly<Omit<DoctorOptions, 'port' | 'lister'>> = Object.freeze({
  seconds: 5,
  poses: true,
  poseTimeoutS: 60,
  // A course board just powered says its second line after ~4.75 s (bus-clear delay(2500) and
  // delay(250), ~1 s of bias, then INFO's first report a second later): 5 s left it no margin.
  identifyTimeoutS: 10,
  settleS: 1,
  clock: systemClock,
  platform: process.platform,
});

/** What the doctor found. */
export interface DoctorReport {
  /** Worst verdict: `fail` makes the command exit non-zero. */
  status: CheckStatus;
  port: string | null;
  checks: CheckResult[];
  /** Device log frames (our firmware) received during the run. */
  deviceLog: string[];
  /** Raw measurement of the link (our firmware), for `--json`. */
  measurement: LinkMeasurement | null;
  /** The poses measured (id, means), for `--json`. */
  poses: { id: string; acc: number[]; gyr: number[]; mag: number[] | null; rotation: number[] | null }[];
}

const POLL_MS = 20;
/** After this long still in the old pose the prompt is repeated in other words, ms. */
const NUDGE_MS = 10_000;

/** Runs the doctor; never throws for device problems (they are checks). */
export async function runDoctor(io: DoctorIo, options: Partial<DoctorOptions> = {}): Promise<DoctorReport> {
  const o: DoctorOptions = { ...DEFAULT_DOCTOR_OPTIONS, ...options };
  checkOption(Number.isFinite(o.seconds) && o.seconds > 0, 'seconds', `must be > 0 s, got ${o.seconds}`);
  checkOption(Number.isFinite(o.poseTimeoutS) && o.poseTimeoutS > 0, 'poseTimeoutS', `must be > 0 s, got ${o.poseTimeoutS}`);
  const checks: CheckResult[] = [];
  const report: DoctorReport = { status: 'skip', port: null, checks, deviceLog: [], measurement: null, poses: [] };
  const finish = (): DoctorReport => {
    report.status = worstStatus(checks);
    return report;
  };

  const ports = await listPorts(o.lister, undefined, o.platform);
  const choice = choosePort(ports, o.port, o.platform);
  report.port = choice.path;
  if (choice.path === null) {
    checks.push(choice.check);
    return finish();
  }
  const path = choice.path;
  const denied = accessProblem(path);
  if (denied !== null) {
    checks.push(result('port', 'serial port', 'fail', `${path}: ${denied}`, path, denied === 'permission denied' ? permissionAdvice(o.platform) : openFailureAdvice(denied, o.platform)));
    return finish();
  }
  checks.push(choice.check);

  const d = new DoctorDevice(path, o.clock, (l) => {
    report.deviceLog.push(l);
    io.say(l);
  });
  try {
    io.say(`opening ${path} …`);
    await d.start();
    const opened = await waitFor(o.clock, () => d.sourceState !== 'connecting' && d.sourceState !== 'closed', 3000);
    if (!opened || d.sourceState !== 'open') {
      const err = d.source.status().error;
      const message = err?.message ?? `the port did not open (${d.sourceState})`;
      checks[checks.length - 1] = result('port', 'serial port', 'fail', message, path, openFailureAdvice(message, o.platform));
      return finish();
    }
    // The first words: an info frame (ours), a course firmware's lines, or silence.
    await waitFor(o.clock, () => d.identified(), o.identifyTimeoutS * 1000);
    const evidence = d.evidence();
    const fw = firmwareChecks(evidence);
    if (fw[0].status === 'fail' || evidence.stream === 'text') checks.push(...fw);
    if (fw[0].status === 'fail') return finish();

    if (evidence.stream === 'text') {
      io.say(`course board: measuring for ${o.seconds} s …`);
      const lines0 = d.textRecords;
      const t0 = o.clock.now();
      await sleep(o.clock, o.seconds * 1000);
      checks.push(...courseSensorChecks(d.course.status(), d.textRecords - lines0, (o.clock.now() - t0) / 1000));
      return finish();
    }

    const info = evidence.info!;
    if ((info.status & STATUS_STREAMING) === 0) {
      try {
        await d.link.send({ kind: 'start' });
      } catch (err) {
        io.say(`START failed: ${(err as Error).message}`);
      }
    }
    const capture = new PoseCapture(1 / info.rateHz);
    d.onSample = (s) => {
      capture.push(s);
    };
    // --- the link over a few seconds (and, without poses, a still moment if there is one) ---
    // The first moments after an open are start-up (the firmware's own, the host's port buffers): not measured.
    await sleep(o.clock, o.settleS * 1000);
    io.say(`measuring the link for ${o.seconds} s …`);
    const interactive = o.poses && io.keys !== undefined;
    let still: RestWindow | null = null;
    const mags: number[] = [];
    if (!interactive) capture.expectPose();
    const m = await d.measure(o.seconds * 1000, (s) => {
      const w = capture.push(s);
      if (w !== null && still === null) still = w;
      if (s.mag !== null) mags.push(vec3Norm(s.mag));
    });
    report.measurement = m;
    // The set-up as it stands after the measurement (INT polling, for one, is found only after a few periods).
    checks.push(...firmwareChecks(d.evidence()), ...linkChecks(m));
    const magPresent = d.session.info !== null && checks.some((c) => c.id === 'magnetometer' && c.status === 'pass');

    if (!interactive) {
      const why = o.poses ? 'stdin is not a terminal' : '--no-poses';
      const w = still as RestWindow | null;
      if (w !== null) {
        checks.push(stillGravityCheck(w), gyroBiasCheck([w]));
      } else {
        checks.push(result('gravity', 'gravity at rest', 'skip', 'the board moved during the whole measurement', null, 'leave it still on the table for a gravity and gyro-bias check'));
        checks.push(gyroBiasCheck([]));
      }
      if (magPresent) checks.push(magFieldCheck(mags.length > 0 ? [median(mags)] : []));
      checks.push(result('poses', 'guided poses', 'skip', `not run (${why})`, null, 'run `imu-bridge doctor` in a terminal to check each axis'));
      return finish();
    }

    // --- guided poses ---
    capture.cancel();
    const windows: RestWindow[] = [];
    const stepChecks: CheckResult[] = [];
    const keys = io.keys!;
    let key: string | null = null;
    const onKey = (b: Buffer): void => {
      const k = b.toString('latin1');
      if (k.includes('\u0003') || k.includes('q')) key = 'q';
      else if (k.includes('s')) key = 's';
    };
    keys.setRawMode(true);
    keys.on('data', onKey);
    keys.resume();
    try {
      io.say(`guided check: ${POSE_STEPS.length} poses. Each is measured once the board is still (keys: s skip a step, q stop).`);
      let n = 0;
      for (const step of POSE_STEPS) {
        n++;
        io.say(`[${n}/${POSE_STEPS.length}] ${step.prompt} Then hold it still …`);
        let got: RestWindow | null = null;
        key = null;
        capture.expectPose();
        d.onSample = (s) => {
          const w = capture.push(s);
          if (w !== null) got = w;
        };
        const asked = o.clock.now();
        let nudged = false;
        await waitFor(
          o.clock,
          () => {
            // Still where it was after a while: the user may not have understood the prompt.
            if (!nudged && capture.state === 'waiting' && capture.still && o.clock.now() - asked > NUDGE_MS) {
              nudged = true;
              io.say('    (the board is still, but not in a new pose yet: move it as asked, or press s to skip)');
            }
            return got !== null || key !== null || !d.open;
          },
          o.poseTimeoutS * 1000,
        );
        d.onSample = (s) => void capture.push(s);
        const w = got as RestWindow | null;
        if (w === null) {
          capture.cancel();
          const reason = key === 's' ? 'skipped' : key === 'q' ? 'stopped' : !d.open ? 'the port closed' : `not still in a new pose within ${o.poseTimeoutS} s`;
          stepChecks.push(result(`gravity-${step.id}`, `gravity, ${step.up} up`, 'skip', reason, null));
          if (key === 'q' || !d.open) break;
          continue;
        }
        windows.push(w);
        report.poses.push({ id: step.id, acc: [...w.acc], gyr: [...w.gyr], mag: w.mag === null ? null : [...w.mag], rotation: w.rotation === null ? null : [...w.rotation] });
        const g = gravityCheck(step, w);
        stepChecks.push(g);
        io.say(`    ${g.status.toUpperCase()}: ${g.figure}`);
        if (step.turn !== undefined) {
          const t = turnCheck(step, w);
          stepChecks.push(t);
          io.say(`    ${t.status.toUpperCase()}: ${t.figure}`);
        }
      }
    } finally {
      keys.off('data', onKey);
      keys.setRawMode(false);
      keys.pause();
    }
    checks.push(...stepChecks, gyroBiasCheck(windows));
    if (magPresent) checks.push(magFieldCheck(windows.filter((w) => w.mag !== null).map((w) => vec3Norm(w.mag!))));
    checks.push(...axisAgreementChecks(windows).filter((c) => c.id !== 'mag-axes' || magPresent));
    return finish();
  } finally {
    await d.stop();
  }
}

/** Why `path` cannot be opened for reading and writing, or null (also null when it is no file: a COM port). */
function accessProblem(path: string): string | null {
  try {
    accessSync(path, fsConstants.R_OK | fsConstants.W_OK);
    return null;
  } catch (err) {
    const code = (err as NodeJS.ErrnoException).code;
    if (code === 'EACCES' || code === 'EPERM') return 'permission denied';
    if (code === 'ENOENT') return /^COM\d+$/i.test(path) ? null : 'no such file (unplugged?)';
    return null;
  }
}

function median(xs: readonly number[]): number {
  const s = [...xs].sort((a, b) => a - b);
  return s[s.length >> 1];
}

function sleep(clock: Clock, ms: number): Promise<void> {
  return new Promise((res) => clock.setTimeout(res, ms));
}

/** Resolves true once `cond()` holds (checked every POLL_MS), false after `timeoutMs`. */
function waitFor(clock: Clock, cond: () => boolean, timeoutMs: number): Promise<boolean> {
  return new Promise((res) => {
    if (cond()) {
      res(true);
      return;
    }
    const end = clock.now() + timeoutMs;
    const h: TimerHandle = clock.setInterval(() => {
      const ok = cond();
      if (ok || clock.now() >= end) {
        clock.clearInterval(h);
        res(ok);
      }
    }, POLL_MS);
  });
}

/** The device side: serial source → session (and link, course control), as the pipeline wires them. */
class DoctorDevice {
  readonly source: SerialSource;
  readonly session: DeviceSession;
  readonly link: DeviceLink;
  readonly course: CourseBoardControl;
  sourceState: SourceStatus['state'] = 'closed';
  open = false;
  textRecords = 0;
  onSample: ((s: ImuSample) => void) | null = null;
  private info: InfoFrame | null = null;
  private unsupported: UnknownInfoFrame | null = null;
  private bytes = 0;
  private readonly logs: string[] = [];
  private measuring: ((s: ImuSample) => void) | null = null;

  constructor(path: string, private readonly clock: Clock, private readonly log: (line: string) => void) {
    this.source = new SerialSource({ path, clock });
    this.link = new DeviceLink(this.source, { log: (_l, m) => this.log(m), changed: () => undefined }, { timers: { setTimeout: (fn, ms) => clock.setTimeout(fn, ms), clearTimeout: (h) => clock.clearTimeout(h as TimerHandle) } });
    this.course = new CourseBoardControl((b) => this.source.write(b), (_l, m) => this.log(m), { now: () => clock.now() });
    this.session = new DeviceSession({
      sample: (s) => {
        this.measuring?.(s);
        this.onSample?.(s);
      },
      info: (info) => {
        this.info = info;
        this.link.info(info);
      },
      log: (_level, message) => {
        this.logs.push(message);
        if (message.startsWith('device: ')) this.log(message);
      },
      reset: () => undefined,
      text: (r) => {
        this.textRecords++;
        this.course.record(r);
      },
      ack: (a) => this.link.ack(a),
      unsupported: (f) => {
        this.unsupported = f;
        this.link.unsupported(f);
      },
      kind: (k) => this.link.streamKind(k),
    });
    this.source.on('data', (chunk: Buffer) => {
      this.bytes += chunk.length;
      this.session.push(chunk);
    });
    this.source.on('status', (s: SourceStatus) => {
      const wasOpen = this.open;
      this.sourceState = s.state;
      this.open = s.state === 'open';
      if (this.open && !wasOpen) {
        this.session.portOpened();
        this.course.portOpened();
        this.link.opened();
      } else if (!this.open && wasOpen) this.link.closed();
    });
  }

  async start(): Promise<void> {
    this.source.start();
  }

  async stop(): Promise<void> {
    this.link.stop();
    await this.source.stop();
  }

  /** An info frame, an unknown version, or a course firmware told apart. */
  identified(): boolean {
    if (this.info !== null || this.unsupported !== null) return true;
    return this.session.stream === 'text' && this.course.status().firmware !== 'unknown';
  }

  evidence(): FirmwareEvidence {
    return {
      stream: this.session.stream,
      info: this.info,
      unsupported: this.unsupported,
      course: this.session.stream === 'text' ? this.course.status() : null,
      bytes: this.bytes,
      logs: [...this.logs],
    };
  }

  /** Counts over `ms` of host time; `each` sees every converted sample. */
  async measure(ms: number, each: (s: ImuSample) => void): Promise<LinkMeasurement> {
    const c0 = this.session.counters();
    const i0 = this.info;
    let first: number | null = null;
    let last = 0;
    let converted = 0;
    this.measuring = (s) => {
      if (first === null) first = s.t;
      last = s.t;
      converted++;
      each(s);
    };
    const t0 = this.clock.now();
    await sleep(this.clock, ms);
    this.measuring = null;
    const c1 = this.session.counters();
    // The periodic info frame is up to a second old: ask for the device's counters as of now.
    const hostSeconds = (this.clock.now() - t0) / 1000;
    try {
      await this.link.send({ kind: 'request_info' });
    } catch {
      // no answer: the last periodic one stands
    }
    const i1 = this.info;
    const delta = (k: keyof SessionCounters): number => c1[k] - c0[k];
    const twoInfos = i0 !== null && i1 !== null && i1 !== i0;
    return {
      hostSeconds,
      deviceSeconds: first === null ? 0 : last - first,
      samples: converted,
      nominalRateHz: i1?.rateHz ?? null,
      lost: delta('lost'),
      overrunFlags: delta('overrun_flags'),
      deviceOverruns: twoInfos ? (i1.overruns - i0.overruns) >>> 0 : null,
      i2cErrorSamples: delta('i2c_errors'),
      deviceI2cErrors: twoInfos ? (i1.i2cErrors - i0.i2cErrors) & 0xffff : null,
      crcErrors: delta('crc_errors'),
      badFrames: delta('bad_frames'),
      duplicates: delta('duplicates'),
      resets: delta('resets'),
    };
  }
}
