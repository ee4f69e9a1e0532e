"""The controller stepped from Python against the Rust closed loop (avc simulate)."""

import numpy as np
import pytest

import avc
from conftest import DATASETS

# The Rust loop and the Python loop run the same compiled step on the same measurements:
# the commands agree to rounding (in practice bit for bit).
TOL = 1e-12


@pytest.fixture(scope="module")
def pulse(design):
    """The whole pulse scenario (10 s, 20000 steps) on the rig's truth model."""
    return avc.simulate(design, "pulse", ["open", "mpc", "mpc-drc"])


@pytest.mark.parametrize("run,drc", [("mpc", False), ("mpc-drc", True)])
def test_python_stepped_controller_equals_the_rust_closed_loop(design, pulse, run, drc):
    rec = pulse[run]
    y = rec["ldv"]  # what the sensor measured, noise included
    cmd = np.column_stack([rec[a + "_cmd"] for a in design.inputs])
    d, scale = pulse.output_delay, pulse.command_scale
    ctl = design.controller(drc=drc)
    u = np.empty_like(cmd)
    for k in range(len(y)):
        u[k] = ctl.step(y[k - d] if k >= d else 0.0) * scale
    assert len(y) == 20000
    assert np.abs(cmd).max() > 1.0  # the controller acts
    assert np.abs(u - cmd).max() <= TOL * np.abs(cmd).max()
    # and the loop it closed attenuates the pulse response
    assert np.std(rec["ldv"]) < np.std(pulse["open"]["ldv"])


def test_reset_step_into_and_inputs_agree(design, pulse):
    y = pulse["mpc"]["ldv"][:500]
    ctl = design.controller(drc=False)
    first = np.array([ctl.step(v) for v in y])
    ctl.reset()
    out = np.empty(ctl.ninputs)
    second = np.empty_like(first)
    for k, v in enumerate(y):
        ctl.step_into(np.array([v]), out)
        second[k] = out
    np.testing.assert_array_equal(first, second)
    ctl.reset()
    third = np.array([ctl.step([v]) for v in y])
    np.testing.assert_array_equal(first, third)
    assert ctl.ts == design.ts == 5e-4
    assert (ctl.ninputs, ctl.noutputs) == (2, 1)
    err, dhat = ctl.telemetry()
    assert err is not None


def test_bad_measurements_raise_avc_error(design):
    ctl = design.controller()
    with pytest.raises(avc.AvcError, match="expected 1 measurements, found 2"):
        ctl.step([1.0, 2.0])
    with pytest.raises(avc.AvcError, match="expected 2 elements"):
        ctl.step_into(0.0, np.empty(3))
    with pytest.raises(avc.AvcError, match="saturation"):
        design.controller(saturation="clip")


def test_design_from_a_dict_and_its_errors(plant):
    gen = DATASETS / "appendix_a" / "disturbance.json"
    d = avc.design(plant, gen, {"mpc": {"r_weight": 30.0}, "constraints": {"umax": [2.0]},
                                "observer": {"rf": 2.0}})
    assert d.settings["observer"]["rf"] == 2.0
    assert d.settings == avc.design(plant, gen, DATASETS / "rig" / "design.toml").settings
    assert d.full_loop_radius < 1.0
    assert np.all(np.abs(d.eigenvalues) < 1.0)
    with pytest.raises(avc.AvcError, match="horizn"):
        avc.design(plant, gen, {"mpc": {"horizn": 3}})
    with pytest.raises(avc.AvcError, match="missing.json"):
        avc.design("missing.json", gen)
    with pytest.raises(avc.AvcError, match="unknown scenario"):
        avc.simulate(d, "pulses", ["open"])
