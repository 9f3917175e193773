import { describe, expect, it } from 'vitest';
import { routeCourseKeys } from '../../server/src/cli/course-terminal.js';
import type { Pipeline } from '../../server/src/pipeline/pipeline.js';
import type { CourseWsServer } from '../../server/src/outputs/course-ws.js';

function fakes(stream: 'binary' | 'text'): { pipeline: Pipeline; ws: CourseWsServer; written: string[]; commands: string[]; resets: number[] } {
  const written: string[] = [];
  const commands: string[] = [];
  const resets: number[] = [];
  const pipeline = {
    stream,
    source: { write: (b: Buffer) => (written.push(b.toString()), true) },
    command: (c: { cmd: string }) => (commands.push(c.cmd), Promise.resolve({})),
  } as unknown as Pipeline;
  const ws = { mode: 2, resetGyro: () => resets.push(1) } as unknown as CourseWsServer;
  return { pipeline, ws, written, commands, resets };
}

describe('routeCourseKeys', () => {
  it("sends keys to a course board as typed (as the course's server did)", () => {
    const f = fakes('text');
    routeCourseKeys(Buffer.from('2rb'), f.pipeline, f.ws, () => undefined);
    expect(f.written).toEqual(['2rb']);
    expect(f.ws.mode).toBe(2);
  });

  it("with our device acts like the firmware's keys on the computed lines", () => {
    const f = fakes('binary');
    routeCourseKeys(Buffer.from('1rb'), f.pipeline, f.ws, () => undefined);
    expect(f.written).toEqual([]);
    expect(f.ws.mode).toBe(1);
    expect(f.resets).toEqual([1]);
    expect(f.commands).toEqual(['resetFilter', 'estimateBias']);
  });
});
