"""avc.identify recovers a beam's modes; models and their errors."""

import numpy as np
import pytest

import avc
from conftest import DATASETS

# A three-mode beam in modal form (Hz, damping ratio), two actuators, one velocity sensor.
BEAM = [(12.0, 0.01), (55.0, 0.004), (140.0, 0.02)]


def beam():
    n = 2 * len(BEAM)
    a = np.zeros((n, n))
    b = np.zeros((n, 2))
    c = np.zeros((1, n))
    for k, (f, z) in enumerate(BEAM):
        w = 2 * np.pi * f
        i = 2 * k
        a[i:i + 2, i:i + 2] = [[0.0, 1.0], [-w * w, -2 * z * w]]
        b[i + 1] = [1.0 + 0.3 * k, 0.5 - 0.2 * k]
        c[0, i + 1] = 1.0
    return avc.Model(a, b, c, np.zeros((1, 2)), inputs=["p1", "p2"], outputs=["v"])


def test_identify_recovers_a_noise_free_beam():
    truth = beam()
    f = np.linspace(1.0, 250.0, 1000)
    h = truth.freqresp(f)
    assert h.shape == (1000, 1, 2)
    model = avc.identify(f, h, 6, d_zero=True, inputs=["p1", "p2"], outputs=["v"])
    np.testing.assert_allclose(model.modes(), truth.modes(), rtol=1e-6)
    np.testing.assert_allclose(model.modes()[:, 0], [m[0] for m in BEAM], rtol=1e-9)
    assert model.fit < 1e-6
    np.testing.assert_allclose(model.freqresp(f), h, rtol=1e-5, atol=1e-9 * np.abs(h).max())
    assert model.inputs == ["p1", "p2"] and model.outputs == ["v"]
    assert model.a.shape == (6, 6) and model.b.shape == (6, 2)
    assert model.c.shape == (1, 6) and model.d.shape == (1, 2)
    assert model.ts is None
    assert model.singular_values[0] == 1.0


def test_identify_finds_the_rig_modes_from_the_measured_frf(plant):
    """The rig's measured plant FRF against the rig's truth (datasets/README.md): the three
    modes within 0.05 % in frequency; damping within 20 % (mode 1 is 0.85 % against 0.73 %:
    Hann leakage on a resonance narrower than two lines, documented in datasets/README.md)."""
    truth = avc.load_model(DATASETS / "rig" / "truth.json").modes()[:3]
    got = plant.modes()
    assert got.shape == (3, 2)
    np.testing.assert_allclose(got[:, 0], truth[:, 0], rtol=5e-4)
    np.testing.assert_allclose(got[:, 1], truth[:, 1], rtol=0.2)


def test_discrete_identification_needs_ts():
    f = np.linspace(1.0, 250.0, 200)
    h = beam().freqresp(f)
    with pytest.raises(avc.AvcError, match="needs ts"):
        avc.identify(f, h, 6, domain="discrete")
    model = avc.identify(f, h, 6, domain="discrete", ts=1e-3)
    assert model.ts == 1e-3
    np.testing.assert_allclose(model.modes()[:, 0], [m[0] for m in BEAM], rtol=1e-6)


@pytest.mark.parametrize(
    "kwargs,needle",
    [
        (dict(order="many"), "order"),
        (dict(order=6, weight="coherence"), "coherence"),
        (dict(order=6, stable="always"), "stable"),
        (dict(order=6, refine="ls"), "refine"),
        (dict(order=6, fmin=300.0), "band"),
    ],
)
def test_bad_identification_requests_raise_avc_error(kwargs, needle):
    f = np.linspace(1.0, 250.0, 200)
    h = beam().freqresp(f)
    with pytest.raises(avc.AvcError, match=needle):
        avc.identify(f, h, **kwargs)


def test_nan_in_the_frf_raises_avc_error():
    f = np.linspace(1.0, 250.0, 200)
    h = beam().freqresp(f)
    h[3, 0, 1] = np.nan
    with pytest.raises(avc.AvcError, match="finite"):
        avc.identify(f, h, 6)


def test_bad_model_matrices_raise_avc_error():
    with pytest.raises(avc.AvcError):
        avc.Model(np.eye(2), np.ones((3, 1)), np.ones((1, 2)), np.zeros((1, 1)))
    with pytest.raises(avc.AvcError, match="2-D"):
        avc.Model(np.eye(2), np.ones(2), np.ones((1, 2)), np.zeros((1, 1)))
