import { describe, it, expect } from 'vitest';
import { parseClientMessage } from '../../server/src/server/command-schema.js';

const cmd = (c: string, args?: unknown, id: unknown = 1): string => JSON.stringify({ type: 'cmd', id, cmd: c, ...(args === undefined ? {} : { args }) });

describe('parseClientMessage', () => {
  it('accepts every documented command', () => {
    const ok: Array<[string, unknown]> = [
      ['get_status', undefined],
      ['set_filter', { name: 'vqf' }],
      ['set_params', { params: { tauAcc: 3 } }],
      ['set_params', { filter: 'madgwick', params: { beta: 0.1, useMag: false } }],
      ['set_compare', { filters: ['madgwick', 'mahony'] }],
      ['set_predict', { enabled: true, horizon_ms: 40 }],
      ['reset_filter', {}],
      ['estimate_bias', { seconds: 3 }],
      ['record_start', { name: 'walk-1.dump' }],
      ['record_stop', undefined],
      ['replay_pause', undefined],
      ['replay_resume', undefined],
      ['replay_speed', { speed: 2 }],
      ['mag_cal_start', undefined],
      ['mag_cal_stop', undefined],
    ];
    for (const [c, a] of ok) {
      const r = parseClientMessage(cmd(c, a));
      expect(r.ok, `${c} ${JSON.stringify(r)}`).toBe(true);
      if (r.ok) expect(r.command.cmd).toBe(c);
    }
  });

  it('fills defaults', () => {
    const r = parseClientMessage(cmd('estimate_bias'));
    expect(r.ok && r.command).toEqual({ cmd: 'estimate_bias', seconds: 2 });
  });

  it.each([
    ['not json', '{'],
    ['not an object', '[1,2]'],
    ['wrong type', JSON.stringify({ type: 'x', id: 1, cmd: 'get_status' })],
    ['bad id', JSON.stringify({ type: 'cmd', id: { a: 1 }, cmd: 'get_status' })],
    ['extra field', JSON.stringify({ type: 'cmd', id: 1, cmd: 'get_status', x: 1 })],
    ['args not object', JSON.stringify({ type: 'cmd', id: 1, cmd: 'get_status', args: 3 })],
    ['unknown arg', cmd('get_status', { x: 1 })],
    ['speed range', cmd('replay_speed', { speed: 11 })],
    ['speed NaN-ish', cmd('replay_speed', { speed: '2' })],
    ['horizon range', cmd('set_predict', { enabled: true, horizon_ms: 101 })],
    ['enabled type', cmd('set_predict', { enabled: 1 })],
    ['bias range', cmd('estimate_bias', { seconds: 0.1 })],
    ['compare too many', cmd('set_compare', { filters: ['a', 'b', 'c', 'd', 'e', 'f', 'g'] })],
    ['compare dup', cmd('set_compare', { filters: ['a', 'a'] })],
    ['record traversal', cmd('record_start', { name: '../x' })],
    ['record dotdot', cmd('record_start', { name: '..' })],
    ['record slash', cmd('record_start', { name: 'a/b' })],
    ['params empty', cmd('set_params', { params: {} })],
    ['params proto', '{"type":"cmd","id":1,"cmd":"set_params","args":{"params":{"__proto__":{"x":1}}}}'],
    ['params nested', cmd('set_params', { params: { a: { b: 1 } } })],
    ['oversized', cmd('set_filter', { name: 'x'.repeat(5000) })],
  ])('refuses %s with IMU_ERR_BAD_MESSAGE', (_label, text) => {
    const r = parseClientMessage(text);
    expect(r.ok).toBe(false);
    if (!r.ok) expect(r.code).toBe('IMU_ERR_BAD_MESSAGE');
  });

  it('unknown commands get IMU_ERR_UNKNOWN_COMMAND and keep the id', () => {
    const r = parseClientMessage(cmd('format_disk', undefined, 'abc'));
    expect(r).toMatchObject({ ok: false, id: 'abc', code: 'IMU_ERR_UNKNOWN_COMMAND' });
    const p = parseClientMessage(cmd('__proto__'));
    expect(p).toMatchObject({ ok: false, code: 'IMU_ERR_UNKNOWN_COMMAND' });
  });
});
