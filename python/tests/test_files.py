"""Round trips through the project's files: FRF CSV, model JSON, design JSON, runs directory."""

import json

import numpy as np
import pytest

import avc
from conftest import DATASETS


def test_frf_csv_round_trip_is_exact(tmp_path):
    f, h, coh = avc.read_frf(DATASETS / "rig" / "plant_frf.csv")
    frf = avc.read_frf(DATASETS / "rig" / "plant_frf.csv", full=True)
    assert frf.inputs == ["piezo1", "piezo2", "shaker"] and frf.outputs == ["ldv"]
    out = tmp_path / "frf.csv"
    avc.write_frf(out, f, h, coh, outputs=frf.outputs, inputs=frf.inputs)
    f2, h2, coh2 = avc.read_frf(out)
    np.testing.assert_array_equal(f2, f)
    np.testing.assert_array_equal(h2, h)
    np.testing.assert_array_equal(coh2, coh)
    back = avc.read_frf(out, full=True)
    assert back.inputs == frf.inputs and back.outputs == frf.outputs


def test_estimated_frf_saves_with_its_std(tmp_path):
    fs, ch = avc.read_record(DATASETS / "rig" / "plant_record.csv")
    est = avc.frf(ch["shaker"], ch["ldv"], fs, nperseg=512, inputs=["shaker"], outputs=["ldv"])
    est.save(tmp_path / "e.csv")
    back = avc.read_frf(tmp_path / "e.csv", full=True)
    np.testing.assert_array_equal(back.h, est.h)
    np.testing.assert_array_equal(back.std, est.std)
    header = [l for l in (tmp_path / "e.csv").read_text().splitlines() if not l.startswith("#")][0]
    assert header.startswith("freq_hz,ldv/shaker.re,ldv/shaker.im")


def test_write_frf_refuses_bad_arrays(tmp_path):
    f = np.array([1.0, 2.0, 2.0])
    with pytest.raises(avc.AvcError, match="increase"):
        avc.write_frf(tmp_path / "x.csv", f, np.ones(3, complex))
    with pytest.raises(avc.AvcError, match="lines"):
        avc.write_frf(tmp_path / "x.csv", [1.0, 2.0], np.ones(3, complex))
    with pytest.raises(avc.AvcError):
        avc.write_frf(tmp_path / "x.csv", [1.0, 2.0], np.ones(2), outputs=["bad name"])


def test_model_json_round_trip_to_the_last_bit_or_two(tmp_path, plant):
    """The writer prints shortest round-trip decimals; serde_json's default reader (without its
    `float_roundtrip` feature) may land one ulp off, so: within 2 ulp, not bit for bit."""
    plant.save(tmp_path / "plant.json", "identified in a test")
    back = avc.load_model(tmp_path / "plant.json")
    for m in "abcd":
        np.testing.assert_allclose(getattr(back, m), getattr(plant, m), rtol=4.5e-16, atol=0)
    assert back.inputs == plant.inputs and back.outputs == plant.outputs
    assert json.loads(back.to_json())["domain"] == "continuous"


def test_appendix_a_plant_reads(tmp_path):
    p = avc.load_model(DATASETS / "appendix_a" / "plant.json")
    assert p.inputs == ["piezo1", "piezo2", "shaker"] and p.outputs == ["ldv"]
    assert p.modes().shape == (3, 2)


def test_missing_and_malformed_files_raise_avc_error(tmp_path):
    with pytest.raises(avc.AvcError, match="missing.csv"):
        avc.read_frf(tmp_path / "missing.csv")
    bad = tmp_path / "bad.json"
    bad.write_text('{"domain": "continuous"}')
    with pytest.raises(avc.AvcError, match="bad.json"):
        avc.load_model(bad)
    with pytest.raises(avc.AvcError, match="format"):
        avc.read_record(DATASETS / "rig" / "plant_record.csv", format="xls")


def test_record_reads_every_channel():
    fs, ch = avc.read_record(DATASETS / "rig" / "plant_record.csv")
    assert fs == 2048.0
    assert list(ch) == ["piezo1", "piezo2", "shaker", "ldv", "force", "acc"]
    assert all(v.shape == (4096,) for v in ch.values())


def test_design_json_round_trip(tmp_path, design):
    design.save(tmp_path / "design.json")
    back = avc.load_design(tmp_path / "design.json")
    # rebuilt from the stored models (read to an ulp, see above) and checked by load_design
    np.testing.assert_allclose(back.gain, design.gain, rtol=1e-9)
    assert back.settings == design.settings


def test_runs_directory_round_trip_and_analyze(tmp_path, design):
    runs = avc.simulate(design, "pulse", ["open", "mpc"], duration=2.0, out=tmp_path / "runs")
    back = avc.read_runs(tmp_path / "runs")
    assert back.controllers == ["open", "mpc"]
    for c in runs.controllers:
        for name, data in runs[c].items():
            np.testing.assert_array_equal(back[c][name], data)
    res = avc.analyze(tmp_path / "runs", out=tmp_path / "RESULTS.json")
    assert res == avc.analyze(runs)
    assert res == json.loads((tmp_path / "RESULTS.json").read_text())
    assert [r["controller"] for r in res["runs"]] == ["open", "mpc"]
    mpc = res["runs"][1]
    assert mpc["versus_open"]["rms_ratio"] < 1.0
