"""Times the reference C++ VQF (PyPI `vqf`) for `npm run bench`: one batch update over the samples in
a raw float64 file (rows of gyr[3], acc[3], mag[3]), mag on every sample. updateBatch writes, per
sample, the 6D and 9D quaternions, delta, bias, bias sigma and the rest and disturbance flags into
arrays it allocates; that is timed with it. Prints `NS_PER_UPDATE <ns>` as process CPU time (what a
loaded machine distorts least; wall time after `WALL`). Usage: python3 vqf_cpp_bench.py FILE TS_SECONDS"""
import sys
import time

import numpy as np
from vqf import VQF


def main() -> None:
    path, ts = sys.argv[1], float(sys.argv[2])
    data = np.fromfile(path, dtype=np.float64).reshape(-1, 9)
    gyr = np.ascontiguousarray(data[:, 0:3])
    acc = np.ascontiguousarray(data[:, 3:6])
    mag = np.ascontiguousarray(data[:, 6:9])
    f = VQF(ts)
    c0 = time.process_time_ns()
    t0 = time.perf_counter_ns()
    f.updateBatch(gyr, acc, mag)
    wall = time.perf_counter_ns() - t0
    cpu = time.process_time_ns() - c0
    print(f'NS_PER_UPDATE {cpu / len(data):.1f} WALL {wall / len(data):.1f}')


if __name__ == '__main__':
    main()
