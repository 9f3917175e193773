/** The runner's early exits, before any device talks: no port listed, a port that is not there. */
import { describe, expect, it } from 'vitest';
import { runDoctor } from '../../server/src/doctor/doctor-runner.js';

describe('runDoctor without a board', () => {
  it('fails the port check when nothing is listed and says where to look (Windows)', async () => {
    const said: string[] = [];
    const r = await runDoctor({ say: (t) => said.push(t) }, { lister: async () => [], platform: 'win32' });
    expect(r.status).toBe('fail');
    expect(r.port).toBeNull();
    expect(r.checks).toHaveLength(1);
    expect(r.checks[0]).toMatchObject({ id: 'port', status: 'fail' });
    expect(r.checks[0].advice).toContain('Device Manager');
    expect(said).toEqual([]);
  });

  it('fails a given port that does not exist, without opening anything', async () => {
    const r = await runDoctor({ say: () => undefined }, { port: '/nonexistent/ttyACM9', lister: async () => [], platform: 'linux' });
    expect(r.checks).toEqual([expect.objectContaining({ id: 'port', status: 'fail', figure: '/nonexistent/ttyACM9: no such file (unplugged?)' })]);
    expect(r.checks[0].advice).toContain('charge-only cable');
  });

  it('refuses a bad option at once', async () => {
    await expect(runDoctor({ say: () => undefined }, { seconds: 0 })).rejects.toMatchObject({ code: 'IMU_ERR_BAD_OPTION' });
  });
});
