"""Shared fixtures."""

from __future__ import annotations

import pytest

from rollwing_ros.aero.uvlm import VortexLattice
from rollwing_ros.validation import aero_cases


@pytest.fixture(scope="session")
def wing_model() -> VortexLattice:
    """The paper's 3-D wing at a coarse lattice (fast), antisymmetric images."""
    return VortexLattice.assemble(aero_cases.wing_lattice(km=12, kn=6, n_wake=24))


@pytest.fixture(scope="session")
def airfoil_model() -> VortexLattice:
    """The Table 1 airfoil at the paper's lattice."""
    return VortexLattice.assemble(aero_cases.airfoil_lattice())


@pytest.fixture(scope="session")
def gearing_rig():
    """The experimental rig, its steady model and the gearing sensitivities from 5 to 35 m/s."""
    import numpy as np

    from rollwing_ros.aeroelastic import gearing
    from rollwing_ros.aeroelastic.config import load_config
    from rollwing_ros.aeroelastic.steady import SteadyAeroelastic

    cfg = load_config("experimental_rig")
    model = SteadyAeroelastic(cfg.build_lattice(), cfg.elastic_axis)
    return cfg, model, gearing.sensitivities(model, cfg, np.linspace(5.0, 35.0, 121))
