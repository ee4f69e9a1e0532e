#!/usr/bin/env python3
"""Time scipy on the data of benches/welch.rs (run that bench first; it writes the record).

Same outputs as the Rust bench: for each of the 3 responses, csd (-> H1 = Pxy / Pxx) and
coherence, periodic Hann, nperseg 16384, noverlap 10923, detrend 'constant', 60 averages.
Single-threaded: the BLAS/OpenMP thread variables are pinned to 1 before numpy is imported.

usage: python3 ident/benches/welch_scipy.py [target/welch_bench_record.f64]
"""
import os
import sys
import time

for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS"):
    os.environ[var] = "1"

import numpy as np  # noqa: E402
import scipy  # noqa: E402
from scipy.signal import coherence, csd, welch  # noqa: E402

here = os.path.dirname(os.path.abspath(__file__))
path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "..", "target", "welch_bench_record.f64")
data = np.fromfile(path, dtype="<f8").reshape(4, -1)
x, ys = data[0], data[1:]
kw = dict(fs=2048.0, window="hann", nperseg=16384, noverlap=10923, detrend="constant")


def run():
    _, pxx = welch(x, **kw)
    out = []
    for y in ys:
        _, pxy = csd(x, y, **kw)
        _, coh = coherence(x, y, **kw)
        out.append((pxy / pxx, coh))
    return out


run()
times = []
for _ in range(10):
    t0 = time.perf_counter()
    run()
    times.append(time.perf_counter() - t0)
times.sort()
print(f"scipy {scipy.__version__}, numpy {np.__version__}: {len(x)} samples, 1 x 3 channels")
print(f"csd + coherence: median {1e3 * times[len(times) // 2]:.1f} ms, min {1e3 * times[0]:.1f} ms over {len(times)} runs")
