"""Times the reference C++ VQF (PyPI `vqf`) for `npm run bench`: batch update over the samples in a
raw float64 file (rows of gyr[3], acc[3], mag[3]), mag on every sample. Prints `NS_PER_UPDATE <ns>`
(best of three runs). Usage: python3 vqf_cpp_bench.py FILE TS_SECONDS"""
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
    best = float('inf')
    for _ in range(3):
        f = VQF(ts)
        t0 = time.perf_counter_ns()
        f.updateBatch(gyr, acc, mag)
        best = min(best, time.perf_counter_ns() - t0)
    print(f'NS_PER_UPDATE {best / len(data):.1f}')


if __name__ == '__main__':
    main()
