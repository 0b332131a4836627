"""Shared fixtures."""

from __future__ import annotations

import os
from collections.abc import Iterator

import pytest
from installation import Installation

from rollwing_ros.aero.uvlm import VortexLattice
from rollwing_ros.ros.plumbing.discovery import use_fast_discovery
from rollwing_ros.validation import aero_cases

# The test process's own participants (Graph, and tests that initialise rclpy themselves) use the
# project's Fast DDS profile as every process of the project does: Fast DDS reads it once, at the
# process's first participant, whichever test creates that.
use_fast_discovery()
# Every test picks its domains from ROLLWING_DOMAINS (rollwing_ros.ros.plumbing.domains): a
# ROS_DOMAIN_ID exported in the shell that runs the suite would put every experiment the tests
# start without a domain of their own on that one domain (the experiment honours it).
os.environ.pop("ROS_DOMAIN_ID", None)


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


INSTALLATION = pytest.StashKey[Installation]()


def pytest_collection_finish(session: pytest.Session) -> None:
    """Start installing the package into an empty venv (tests/installation.py) as soon as the
    install test is collected, so that it runs while the tests before it do."""
    if any(item.path.name == "test_install.py" for item in session.items):
        session.config.stash[INSTALLATION] = Installation().start()


@pytest.fixture(scope="session")
def installation(request: pytest.FixtureRequest) -> Iterator[Installation]:
    """The package installed into an empty venv (started at collection, awaited here)."""
    inst = request.config.stash.get(INSTALLATION, None) or Installation()
    inst.wait()
    yield inst
    inst.remove()
