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
