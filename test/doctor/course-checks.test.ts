/** A course board's own INFO lines as checks; what a text stream cannot show is skipped, with why. */
import { describe, expect, it } from 'vitest';
import { courseSensorChecks } from '../../server/src/doctor/course-checks.js';
import type { CourseBoardStatus } from '../../server/src/pipeline/course-board-control.js';

const base = { firmware: 'orientation', mode: 0, mode_name: 'INFO', reads_per_sec: 950, gyr_bias: [0.4, -0.2, 0.1], acc_bias: [0.1, 0.2, 9.7] } as CourseBoardStatus;

describe('courseSensorChecks', () => {
  it('reads the rate, the bias and |g| from the INFO lines and skips the rest', () => {
    const c = new Map(courseSensorChecks(base, 20, 2).map((x) => [x.id, x]));
    expect(c.get('rate')).toMatchObject({ status: 'pass', value: 950 });
    expect(c.get('gyro-bias')!.status).toBe('pass');
    expect(c.get('gravity')!.status).toBe('pass');
    for (const id of ['loss', 'mag-field', 'poses']) expect(c.get(id)!.status).toBe('skip');
  });

  it('fails a board that reads nothing and warns a big bias', () => {
    const c = new Map(courseSensorChecks({ ...base, reads_per_sec: 0, gyr_bias: [3, 0, 0] }, 20, 2).map((x) => [x.id, x]));
    expect(c.get('rate')!.status).toBe('fail');
    expect(c.get('gyro-bias')!.status).toBe('warn');
  });
});
