/** The report's text and JSON forms. */
import { describe, expect, it } from 'vitest';
import { doctorJson, formatDoctorReport } from '../../server/src/doctor/doctor-report.js';
import type { DoctorReport } from '../../server/src/doctor/doctor-runner.js';
import { worstStatus } from '../../server/src/doctor/check-result.js';

const report: DoctorReport = {
  status: 'fail',
  port: '/dev/ttyACM0',
  checks: [
    { id: 'port', title: 'serial port', status: 'pass', figure: '/dev/ttyACM0', value: '/dev/ttyACM0' },
    { id: 'loss', title: 'lost samples', status: 'fail', figure: '250 of 5000 (5.0 %)', value: 0.05, advice: 'read faster' },
    { id: 'poses', title: 'guided poses', status: 'skip', figure: 'not run', value: null },
  ],
  deviceLog: [],
  measurement: null,
  poses: [],
};

describe('doctor report', () => {
  it('prints one line per check, advice under failures, and a summary', () => {
    const text = formatDoctorReport(report);
    expect(text).toContain('  PASS  serial port   /dev/ttyACM0');
    expect(text).toContain('  FAIL  lost samples  250 of 5000 (5.0 %)');
    expect(text).toMatch(/\n {8} +→ read faster\n/);
    expect(text).toContain('result: FAIL (1 failed, 0 warnings, 1 passed, 1 skipped)');
  });

  it('gives the same as JSON with a version', () => {
    const doc = JSON.parse(doctorJson(report)) as { version: number; checks: unknown[]; status: string };
    expect(doc.version).toBe(1);
    expect(doc.status).toBe('fail');
    expect(doc.checks).toHaveLength(3);
  });

  it('takes the worst verdict', () => {
    expect(worstStatus(report.checks)).toBe('fail');
    expect(worstStatus([])).toBe('skip');
  });
});
