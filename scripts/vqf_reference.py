#!/usr/bin/env python3
"""The authors' reference VQF (PyPI package `vqf`, C++ core) on our trials.

Subcommands (all write files that are committed, so CI needs no Python):
  baseline TRIALS... --out FILE   BROAD scores of the reference VQF per trial, 9D and 6D (JSON:
                                  {"9D": {trial: {total, heading, inclination}}, "6D": {...}}, degrees)
  golden --out FILE               sample-by-sample fixture of the reference filter on a few seconds
                                  of bundled trials (test/fusion/vqf-golden.test.ts)
  timing [--n N]                  C++ batch update time per sample, ns (printed as JSON)
  quats DIR                       the reference's 9D and 6D quaternions for the device-fed series that
                                  scripts/vqf-device-baseline.ts writes into DIR (NAME.f64: n rows of
                                  gyr, acc, mag as float64, mag 0 on rows without a new sample;
                                  NAME.json: gyrTs, magTs); writes NAME.q9.f64 and NAME.q6.f64 (n×4)

Trial files: the CSV format of data/broad/README.md (.csv or .csv.gz). The reference runs with
its default parameters, one IMU sample per row, the magnetometer on every row (as in the VQF
paper's BROAD evaluation), sample period 1/sampling_rate_hz.
"""
import argparse
import importlib.metadata
import base64
import gzip
import json
import os
import sys
import time

import numpy as np
import vqf

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def read_trial(path):
    """Returns dict(name, rate, t, gyr, acc, mag, quat, movement) of a trial CSV."""
    opener = gzip.open if path.endswith('.gz') else open
    name = os.path.basename(path).replace('.gz', '').replace('.csv', '')
    rate = None
    rows = []
    with opener(path, 'rt') as f:
        for line in f:
            if line.startswith('#'):
                key, _, val = line[1:].partition(':')
                if key.strip() == 'trial':
                    name = val.strip()
                elif key.strip() == 'sampling_rate_hz':
                    rate = float(val)
                continue
            if line.startswith('t,'):
                continue
            line = line.strip()
            if line:
                rows.append([float(x) if x != '' else np.nan for x in line.split(',')])
    a = np.array(rows, dtype=float)
    if rate is None:
        rate = (len(a) - 1) / (a[-1, 0] - a[0, 0])
    return {
        'name': name, 'rate': rate, 't': a[:, 0],
        'gyr': np.ascontiguousarray(a[:, 1:4]), 'acc': np.ascontiguousarray(a[:, 4:7]),
        'mag': np.ascontiguousarray(a[:, 7:10]), 'quat': a[:, 10:14], 'movement': a[:, 14] == 1,
    }


def run_reference(tr, use_mag, n=None):
    """Reference VQF batch output over the first n rows (all by default)."""
    n = len(tr['t']) if n is None else n
    f = vqf.VQF(1.0 / tr['rate'])
    if use_mag:
        return f.updateBatch(tr['gyr'][:n].copy(), tr['acc'][:n].copy(), tr['mag'][:n].copy())
    return f.updateBatch(tr['gyr'][:n].copy(), tr['acc'][:n].copy())


def quat_mult(a, b):
    w1, x1, y1, z1 = a.T
    w2, x2, y2, z2 = b.T
    return np.stack([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
                     w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                     w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2], axis=1)


def broad_score(est, tr, six_d):
    """The BROAD metric of data/broad/README.md (same as server/src/dataset/broad-metric.ts), degrees."""
    ref = tr['quat']
    ok = tr['movement'] & np.all(np.isfinite(ref), axis=1)
    inv = ref[ok] * np.array([1, -1, -1, -1])
    e = quat_mult(est[ok], inv)
    e /= np.linalg.norm(e, axis=1, keepdims=True)
    e[e[:, 0] < 0] *= -1
    if six_d:
        h = 2 * np.arctan2(e[:, 3], e[:, 0])
        off = np.arctan2(np.sin(h).sum(), np.cos(h).sum())
        rz = np.array([np.cos(off / 2), 0, 0, -np.sin(off / 2)])
        e = quat_mult(np.tile(rz, (len(e), 1)), e)
    w, z = np.abs(e[:, 0]), np.abs(e[:, 3])
    total = 2 * np.arccos(np.clip(w, -1, 1))
    heading = 2 * np.arctan2(z, w)
    incl = 2 * np.arccos(np.clip(np.sqrt(w * w + z * z), -1, 1))
    rms = lambda v: float(np.degrees(np.sqrt(np.mean(v * v))))
    return {'total': round(rms(total), 4), 'heading': round(rms(heading), 4), 'inclination': round(rms(incl), 4)}


def cmd_baseline(args):
    out = {'source': 'reference VQF (PyPI vqf %s, default parameters, mag on every row)' % importlib.metadata.version('vqf'),
           '9D': {}, '6D': {}}
    for path in args.trials:
        tr = read_trial(path)
        r9 = run_reference(tr, True)
        r6 = run_reference(tr, False)
        out['9D'][tr['name']] = broad_score(r9['quat9D'], tr, False)
        out['6D'][tr['name']] = broad_score(r6['quat6D'], tr, True)
        print('%-45s 9D %6.3f  6D incl %6.3f' % (tr['name'], out['9D'][tr['name']]['total'], out['6D'][tr['name']]['inclination']), file=sys.stderr)
    if args.merge and os.path.exists(args.out):
        with open(args.out) as f:
            old = json.load(f)
        for k in ('9D', '6D'):
            old.setdefault(k, {}).update(out[k])
        old['source'] = out['source']
        out = old
    with open(args.out, 'w') as f:
        json.dump(out, f, indent=1, sort_keys=True)
        f.write('\n')


# Golden segments: trial, seconds from the start. Each covers the initial rest (rest detection and
# rest bias), motion (motion bias estimation) and the magnetometer: 33 is disturbed from the start
# (attached magnet), 30 meets a stationary magnet, 07 is fast and undisturbed.
# Golden segments: (trial, start s, length s); the reference starts fresh at the segment's first row.
# 30 @110: rest detected, then fast motion, first field accepted after 5 s of rotation, then a
#          disturbance (stationary magnet);
# 05 @59:  slow motion, first field accepted, rest in a break (rest bias update);
# 33 @40:  rest, then motion with a magnet attached (field disturbed throughout, motion bias).
GOLDEN = [('30_disturbed_stationary_magnet_C', 110.0, 13.0), ('05_undisturbed_slow_rotation_with_breaks_B', 59.0, 12.0),
          ('33_disturbed_attached_magnet_2cm', 40.0, 6.0)]
QUANT = 1e-9  # quantum of the stored values (≪ the test's 1e-6° = 1.7e-8 rad)


def encode_series(v):
    """Series (n×k) → base64 of gzip'd zigzag LEB128 varints of the second differences of v/QUANT rounded
    (row-major; the decoder in test/fusion/vqf-golden.test.ts sums twice)."""
    ints = np.round(v / QUANT).astype(np.int64)
    z0 = np.zeros((2, ints.shape[1]), dtype=np.int64)
    d = np.diff(np.vstack([z0, ints]), n=2, axis=0).ravel()
    z = (d << 1) ^ (d >> 63)
    out = bytearray()
    for v in z.tolist():
        v &= (1 << 64) - 1
        while True:
            b = v & 0x7F
            v >>= 7
            if v:
                out.append(b | 0x80)
            else:
                out.append(b)
                break
    return base64.b64encode(gzip.compress(bytes(out), 9, mtime=0)).decode()


def runs(flags):
    """Run lengths of a boolean series, starting with a run of False (may be 0)."""
    out, cur, n = [], False, 0
    for v in flags.tolist():
        if bool(v) == cur:
            n += 1
        else:
            out.append(n)
            cur, n = bool(v), 1
    out.append(n)
    return out


def cmd_golden(args):
    fixture = {'about': 'reference VQF (PyPI vqf, default parameters) sample by sample; made by scripts/vqf_reference.py golden',
               'quantum': QUANT, 'segments': []}
    for name, start, seconds in GOLDEN:
        tr = read_trial(os.path.join(ROOT, 'data', 'broad', name + '.csv.gz'))
        k, n = int(round(start * tr['rate'])), int(round(seconds * tr['rate']))
        for key in ('gyr', 'acc', 'mag'):
            tr[key] = tr[key][k:k + n]
        r = run_reference(tr, True, n)
        q6 = r['quat6D'] * np.where(r['quat6D'][:, :1] < 0, -1.0, 1.0)
        fixture['segments'].append({
            'trial': name, 'first': k, 'samples': n, 'dt': 1.0 / tr['rate'],
            'quat6D': encode_series(q6), 'delta': encode_series(r['delta'][:, None]),
            'restRuns': runs(r['restDetected']), 'magDistRuns': runs(r['magDistDetected']),
            'finalBias': [float(x) for x in r['bias'][-1]],
        })
        print('%s: %d samples, rest %d, mag disturbed %d' % (name, n, int(r['restDetected'].sum()), int(r['magDistDetected'].sum())), file=sys.stderr)
    with open(args.out, 'w') as f:
        json.dump(fixture, f, indent=1)
        f.write('\n')


def cmd_quats(args):
    names = sorted(f[:-4] for f in os.listdir(args.dir) if f.endswith('.f64') and not f.endswith(('.q9.f64', '.q6.f64')))
    for name in names:
        base = os.path.join(args.dir, name)
        with open(base + '.json') as f:
            meta = json.load(f)
        data = np.fromfile(base + '.f64', dtype=np.float64).reshape(-1, 9)
        gyr, acc, mag = (np.ascontiguousarray(data[:, k:k + 3]) for k in (0, 3, 6))
        # The C++ update skips the magnetometer on an all-zero sample; magTs is the device's field rate.
        q9 = vqf.VQF(meta['gyrTs'], meta['gyrTs'], meta['magTs']).updateBatch(gyr, acc, mag)['quat9D']
        q6 = vqf.VQF(meta['gyrTs']).updateBatch(gyr, acc)['quat6D']
        np.ascontiguousarray(q9).tofile(base + '.q9.f64')
        np.ascontiguousarray(q6).tofile(base + '.q6.f64')
    print('%d series' % len(names), file=sys.stderr)


def cmd_timing(args):
    n = args.n
    rng = np.random.default_rng(1)
    gyr = rng.normal(0, 0.5, (n, 3))
    acc = rng.normal(0, 0.5, (n, 3)) + [0, 0, 9.81]
    mag = rng.normal(0, 1, (n, 3)) + [0, 20, -40]
    best = {}
    for label, m in (('9D', mag), ('6D', None)):
        ts = []
        for _ in range(args.repeat):
            f = vqf.VQF(0.001)
            t0 = time.perf_counter()
            if m is None:
                f.updateBatch(gyr, acc)
            else:
                f.updateBatch(gyr, acc, m)
            ts.append(time.perf_counter() - t0)
        best[label] = min(ts) / n * 1e9
    print(json.dumps({'ns_per_update_9D': round(best['9D'], 1), 'ns_per_update_6D': round(best['6D'], 1), 'n': n}))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest='cmd', required=True)
    b = sub.add_parser('baseline')
    b.add_argument('trials', nargs='+')
    b.add_argument('--out', required=True)
    b.add_argument('--merge', action='store_true', help='update the trials in an existing file, keep the others')
    g = sub.add_parser('golden')
    g.add_argument('--out', default=os.path.join(ROOT, 'test', 'fixtures', 'vqf-golden.json'))
    t = sub.add_parser('timing')
    t.add_argument('--n', type=int, default=1_000_000)
    t.add_argument('--repeat', type=int, default=5)
    q = sub.add_parser('quats')
    q.add_argument('dir')
    a = p.parse_args()
    {'baseline': cmd_baseline, 'golden': cmd_golden, 'timing': cmd_timing, 'quats': cmd_quats}[a.cmd](a)


if __name__ == '__main__':
    main()
