"""Fixtures of the physics core's aeroelastic tests."""

from __future__ import annotations

import pytest

from rollwing_ros.aeroelastic.config import load_config
from rollwing_ros.aeroelastic.rom import ModalBasis
from rollwing_ros.aeroelastic.steady import SteadyAeroelastic


@pytest.fixture(scope="module")
def rig():
    """The experimental rig at a coarse lattice (fast)."""
    cfg = load_config("experimental_rig")
    cfg = cfg.with_(lattice=cfg.lattice.__class__(km=16, kn=6, n_wake=32))
    return cfg, SteadyAeroelastic(cfg.build_lattice(), cfg.elastic_axis)


@pytest.fixture(scope="module")
def basis(rig):
    return ModalBasis.compute(rig[1].aero)
