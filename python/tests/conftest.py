"""Shared fixtures: the committed datasets and the README pipeline's plant and design."""

from pathlib import Path

import pytest

import avc

REPO = Path(__file__).resolve().parents[2]
DATASETS = REPO / "datasets"


@pytest.fixture(scope="session")
def plant():
    """The 6-state plant identified from the rig's measured FRF (README pipeline)."""
    f, h, _ = avc.read_frf(DATASETS / "rig" / "plant_frf.csv")
    return avc.identify(
        f, h, 6, fmax=250.0, d_zero=True,
        inputs=["piezo1", "piezo2", "shaker"], outputs=["ldv"],
    )


@pytest.fixture(scope="session")
def design(plant):
    """The repetitive MPC on that plant with the paper's generator S and the rig settings."""
    return avc.design(
        plant,
        DATASETS / "appendix_a" / "disturbance.json",
        DATASETS / "rig" / "design.toml",
    )
