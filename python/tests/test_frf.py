"""avc.frf against scipy.signal's csd/welch/coherence on a committed rig record."""

import numpy as np
import pytest
from scipy import signal

import avc
from conftest import DATASETS

RECORD = DATASETS / "rig" / "plant_record.csv"
# The record's excitation band (datasets/README.md): above it the inputs hold only converter
# noise, S_uu is ill-conditioned (cond ~ 5e9) and any two implementations differ by rounding.
BAND = (0.0, 250.0)
TOL = 1e-9


@pytest.fixture(scope="module")
def record():
    fs, ch = avc.read_record(RECORD)
    return fs, ch


def in_band(f):
    return (f > BAND[0]) & (f <= BAND[1])


@pytest.mark.parametrize("window", ["hann", "hamming", "flattop"])
@pytest.mark.parametrize("nperseg,noverlap", [(512, None), (511, None), (1024, 768)])
def test_siso_h1_and_coherence_equal_scipy(record, window, nperseg, noverlap):
    fs, ch = record
    u, y = ch["shaker"], ch["ldv"]
    est = avc.frf(u, y, fs, nperseg=nperseg, noverlap=noverlap, window=window)
    kw = dict(fs=fs, window=window, nperseg=nperseg, noverlap=noverlap)
    f, puu = signal.welch(u, **kw)
    _, puy = signal.csd(u, y, **kw)
    _, coh = signal.coherence(u, y, **kw)
    np.testing.assert_allclose(est.f, f, rtol=0, atol=1e-12)
    h = puy / puu
    band = in_band(f)
    rel = np.abs(est.h[band, 0, 0] - h[band]) / np.abs(h[band])
    assert rel.max() < TOL, rel.max()
    assert np.abs(est.coherence[band, 0, 0] - coh[band]).max() < TOL


def test_mimo_h1_equals_scipy_cross_spectral_matrices(record):
    fs, ch = record
    u = np.column_stack([ch["piezo1"], ch["piezo2"], ch["shaker"]])
    y = np.column_stack([ch["ldv"], ch["acc"]])
    kw = dict(fs=fs, nperseg=1024, noverlap=768)
    est = avc.frf(u, y, fs, nperseg=1024, noverlap=768)
    m, p = u.shape[1], y.shape[1]
    f, _ = signal.welch(u[:, 0], **kw)
    suu = np.empty((len(f), m, m), complex)  # suu[i, j] = E[u_i conj(u_j)]
    syu = np.empty((len(f), p, m), complex)  # syu[k, j] = E[y_k conj(u_j)]
    for i in range(m):
        for j in range(m):
            suu[:, i, j] = signal.csd(u[:, j], u[:, i], **kw)[1]
        for k in range(p):
            syu[:, k, i] = signal.csd(u[:, i], y[:, k], **kw)[1]
    # H1 = S_yu S_uu^-1 line by line
    h = np.linalg.solve(np.transpose(suu, (0, 2, 1)), np.transpose(syu, (0, 2, 1)))
    h = np.transpose(h, (0, 2, 1))
    band = in_band(f)
    rel = np.abs(est.h[band] - h[band]) / np.abs(h[band])
    assert rel.max() < TOL, rel.max()
    assert est.h.shape == (len(f), p, m)
    assert est.coherence.shape == (len(f), p, m)
    assert est.std.shape == (len(f), p, m)


def test_lpm_gives_every_line_with_std(record):
    fs, ch = record
    u = np.column_stack([ch["piezo1"], ch["piezo2"], ch["shaker"]])
    est = avc.frf(u, ch["ldv"], fs, estimator="lpm", fmin=1.0, fmax=250.0)
    df = fs / len(ch["ldv"])
    assert est.df == pytest.approx(df)
    assert est.f[0] >= 1.0 and est.f[-1] <= 250.0
    np.testing.assert_allclose(np.diff(est.f), df)
    assert est.coherence is None
    assert est.std.shape == est.h.shape
    assert np.isfinite(est.h).all() and (est.std >= 0).all()


def test_nan_input_raises_avc_error(record):
    fs, ch = record
    u = ch["shaker"].copy()
    u[10] = np.nan
    with pytest.raises(avc.AvcError, match="not finite"):
        avc.frf(u, ch["ldv"], fs, nperseg=512)
    assert issubclass(avc.AvcError, Exception)


@pytest.mark.parametrize(
    "kwargs,needle",
    [
        (dict(nperseg=100000), "shorter than one segment"),
        (dict(nperseg=512, window="blackman"), "window"),
        (dict(nperseg=512, estimator="h3"), "estimator"),
        (dict(nperseg=512, noverlap=512), "overlap"),
    ],
)
def test_bad_settings_raise_avc_error(record, kwargs, needle):
    fs, ch = record
    with pytest.raises(avc.AvcError, match=needle):
        avc.frf(ch["shaker"], ch["ldv"], fs, **kwargs)


def test_mismatched_lengths_raise_avc_error(record):
    fs, ch = record
    with pytest.raises(avc.AvcError):
        avc.frf(ch["shaker"], ch["ldv"][:-1], fs, nperseg=512)
    with pytest.raises(avc.AvcError, match="dimensions"):
        avc.frf(np.zeros((4, 4, 4)), ch["ldv"], fs, nperseg=512)
