/**
 * What a key typed into `serve --course-ws`'s terminal does (docs/course.md): with a course board
 * it goes to the board as typed, as the course's server forwarded it; with our device the keys act
 * like the course firmware's on the computed lines: `0`–`5` pick the stream mode, `r` resets (our
 * filters, and QG to the identity), `b` re-measures the gyro bias (hold still 2 s).
 */
import type { ImuErrorCode } from '../errors.js';
import type { Pipeline } from '../pipeline/pipeline.js';
import type { CourseWsServer } from '../outputs/course-ws.js';
import type { LogLevel } from '../contract/ws-messages.js';

const MODE_NAMES = ['INFO (nReads/sec)', 'FLAT', 'THREED (QG, EA, QC)', 'GYR', 'ACC', 'QC'];

/** Routes typed `keys`; see the file header. */
export function routeCourseKeys(keys: Buffer, pipeline: Pipeline, courseWs: CourseWsServer, log: (level: LogLevel, message: string, code?: ImuErrorCode) => void): void {
  if (pipeline.stream === 'text') {
    if (!pipeline.source.write(keys)) log('warn', 'course board: the port is not open, key not sent', 'IMU_ERR_PORT_CLOSED');
    return;
  }
  for (const k of keys.toString('latin1')) {
    if (k >= '0' && k <= '5') {
      courseWs.mode = k.charCodeAt(0) - 48;
      log('info', `course endpoint: stream mode ${k} ${MODE_NAMES[courseWs.mode]}`);
    } else if (k === 'r') {
      courseWs.resetGyro();
      pipeline.command({ cmd: 'resetFilter' });
    } else if (k === 'b') {
      Promise.resolve(pipeline.command({ cmd: 'estimateBias', seconds: 2 })).catch((err: { message?: string; code?: ImuErrorCode }) => log('warn', `gyro bias: ${err.message ?? String(err)}`, err.code));
    }
  }
}
