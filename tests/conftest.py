"""Shared fixtures."""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from installation import Installation
from workers import this_worker, worker_share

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
# Under pytest-xdist (scripts/test.sh: two workers) each worker picks from its own share of the
# range, so that two tests running at once are never on one domain (tests/workers.py).
if (_worker := this_worker()) is not None:
    from rollwing_ros.ros.plumbing.domains import DOMAINS_VARIABLE, domain_range

    _lo, _hi = worker_share(*domain_range(), *_worker)
    os.environ[DOMAINS_VARIABLE] = f"{_lo}-{_hi}"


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


INSTALL_ROOT = "rollwing_install_root"


def pytest_collection_finish(session: pytest.Session) -> None:
    """Start installing the package into an empty venv (tests/installation.py) as soon as the
    install test is collected, so that it runs while the tests before it do; under pytest-xdist
    the controller installs (pytest_configure_node) and a worker waits for it."""
    if not any(item.path.name == "test_install.py" for item in session.items):
        return
    root = getattr(session.config, "workerinput", {}).get(INSTALL_ROOT)
    if root is not None:
        session.config.stash[INSTALLATION] = Installation(Path(root), elsewhere=True)
    elif not hasattr(session.config, "workerinput"):
        session.config.stash[INSTALLATION] = Installation().start()


@pytest.hookimpl(optionalhook=True)
def pytest_configure_node(node: Any) -> None:
    """pytest-xdist's controller, for each worker it starts: the one installation, started with
    the first worker (the controller waits idle while the workers test)."""
    config = node.config
    if not _selects_install(config):
        return
    if INSTALLATION not in config.stash:
        config.stash[INSTALLATION] = Installation().start()
    node.workerinput[INSTALL_ROOT] = str(config.stash[INSTALLATION].root)


def _selects_install(config: pytest.Config) -> bool:
    """Whether the paths on the command line (none: testpaths) take in tests/test_install.py."""
    here = Path(__file__).resolve().parent
    target = here / "test_install.py"
    args = [a.split("::")[0] for a in config.args if not a.startswith("-")]
    for a in args or [str(here)]:
        p = Path(a)
        p = (p if p.is_absolute() else Path(config.invocation_params.dir) / p).resolve()
        if p == target or (p.is_dir() and target.is_relative_to(p)):
            return True
    return False


def pytest_unconfigure(config: pytest.Config) -> None:
    """The controller's installation, once every worker is done (left if still installing)."""
    inst = config.stash.get(INSTALLATION, None)
    if inst is not None and not hasattr(config, "workerinput"):
        inst.remove()


@pytest.fixture(scope="session")
def installation(request: pytest.FixtureRequest) -> Iterator[Installation]:
    """The package installed into an empty venv (started at collection, awaited here)."""
    inst = request.config.stash.get(INSTALLATION, None) or Installation()
    inst.wait()
    yield inst
    inst.remove()
