#!/usr/bin/env python3
"""Independent numpy implementation of the continuous-time subspace identification
benchmarked by `ident/benches/subspace.rs` (same algorithm, same data, single BLAS thread):
bilinear map s = alpha (z-1)/(z+1), MAL96 Algorithm 2 (real-form stacked data, QR of the
transpose, SVD of L22, shift invariance), then B, D by least squares on the continuous data.

Cases: App. A plant, 2001 lines (0:0.125:250 Hz), 3 inputs, n = 6, q = 24, D = 0;
S (12 states, synthetic B_S, C_S), 6401 lines (0:0.125:800 Hz), 1 input, n = 12, q = 48, D = 0.

Usage: python3 ident/benches/subspace_numpy.py   (prints the median time per case)
"""
import os

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[var] = "1"

import json
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
MODELS = os.path.join(HERE, "..", "tests", "data", "models.json")


def resolvent(a, s):
    """(s_k I - A)^-1 for every k, batched: N x n x n."""
    n = a.shape[0]
    return np.linalg.inv(s[:, None, None] * np.eye(n) - a)


def frf(a, b, c, d, s):
    return d + c @ resolvent(a, s) @ b


def identify_ct(f_hz, g, n, q, alpha=None):
    N, p, m = g.shape
    w = 2 * np.pi * f_hz
    alpha = w[-1] / 3 if alpha is None else alpha
    z = np.exp(1j * 2 * np.arctan(w / alpha))
    zp = z[None, :] ** np.arange(q)[:, None]  # q x N
    # W (qm x Nm) and G (qp x Nm), columns ordered (k, j).
    W = np.einsum("ik,jl->ijkl", zp, np.eye(m)).reshape(q * m, N * m)
    Gs = np.einsum("ik,kol->iokl", zp, g).reshape(q * p, N * m)
    X = np.vstack([W, Gs])
    Xr = np.hstack([X.real, X.imag])
    r = np.linalg.qr(Xr.T, mode="r")
    r22 = r[q * m:, q * m:]
    _, sv, vt = np.linalg.svd(r22)
    us = vt.T[:, :n]
    ad = np.linalg.lstsq(us[:-p], us[p:], rcond=None)[0]
    cd = us[:p]
    eye = np.eye(n)
    a = alpha * np.linalg.solve(ad + eye, ad - eye)
    c = np.sqrt(2 * alpha) * np.linalg.solve((ad + eye).T, cd.T).T
    # B by least squares (D = 0) on s_k = j w_k.
    s = 1j * w
    phi = (c @ resolvent(a, s)).reshape(N * p, n)
    y = g.reshape(N * p, m)
    bmat = np.linalg.lstsq(np.vstack([phi.real, phi.imag]), np.vstack([y.real, y.imag]), rcond=None)[0]
    return a, bmat, c, sv


def main():
    models = json.load(open(MODELS))
    pl = models["appendix_a_plant"]
    sm = models["appendix_a_S_synthetic"]
    cases = [
        ("plant 2001 lines, 3 inputs, n = 6", pl, "B_full_[B_H]", 250.0, 6),
        ("S 6401 lines, 1 input, n = 12", sm, "B", 800.0, 12),
    ]
    for name, mdl, bkey, fmax, n in cases:
        a, b, c = (np.array(mdl[k], dtype=float) for k in ("A", bkey, "C"))
        d = np.zeros((c.shape[0], b.shape[1]))
        f = np.arange(0, int(round(fmax / 0.125)) + 1) * 0.125
        g = frf(a, b, c, d, 2j * np.pi * f)
        times = []
        for _ in range(7):
            t0 = time.perf_counter()
            ai, bi, ci, _ = identify_ct(f, g, n, 4 * n)
            times.append(time.perf_counter() - t0)
        gh = frf(ai, bi, ci, d, 2j * np.pi * f)
        err = np.linalg.norm(gh - g) / np.linalg.norm(g)
        print(f"{name}: median {np.median(times) * 1e3:.1f} ms, min {min(times) * 1e3:.1f} ms (FRF error {err:.1e})")


if __name__ == "__main__":
    main()
