"""Fixtures of the shadow replay tests: one short synthetic twin run, recorded once per session
with rollwing_ros.shadow_replay.run_twin (R30A at 200 Hz, a quick tunnel), and its shadows."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from shadow_replay.helpers import (
    DWELL,
    SEED,
    SPEEDS,
    VALUES,
    Shadowed,
    Synthetic,
    params_file,
    shadow_cli,
)

from rollwing_ros.aeroelastic.config import RigConfig, load_config
from rollwing_ros.rig.twin_config import TwinConfig, twin_from_dict
from rollwing_ros.ros.nodes import rig_params
from rollwing_ros.shadow_replay import description_dict, plateau_commands, run_twin
from rollwing_ros.shadow_replay.twin_bag import write_bag


@pytest.fixture(scope="session")
def fast_twin() -> tuple[RigConfig, TwinConfig]:
    cfg = load_config("experimental_rig")
    return rig_params.apply(cfg, twin_from_dict(cfg.extra.get("twin")), VALUES)


@pytest.fixture(scope="session")
def synthetic(tmp_path_factory: pytest.TempPathFactory, fast_twin: Any) -> Synthetic:
    """The run, recorded with /rig/description."""
    cfg, twin = fast_twin
    commands = plateau_commands(SPEEDS, DWELL, cfg.eta_te, cfg.eta_le)
    until = len(SPEEDS) * DWELL + 1.0
    bag = tmp_path_factory.mktemp("synthetic") / "run"
    desc = description_dict(cfg, twin, SEED, 0.0, 50.0, "experimental_rig")
    record = run_twin(cfg, twin, commands, until, SEED, 50.0, 0.0, bag, desc)
    return Synthetic(bag, record, cfg, twin, commands, until)


@pytest.fixture(scope="session")
def same(synthetic: Synthetic, tmp_path_factory: pytest.TempPathFactory) -> Shadowed:
    """The run shadowed with its own parameters and seed."""
    out = tmp_path_factory.mktemp("same") / "shadow"
    return shadow_cli([str(synthetic.bag), "--out", str(out)])


@pytest.fixture(scope="session")
def soft(synthetic: Synthetic, tmp_path_factory: pytest.TempPathFactory) -> Shadowed:
    """The run shadowed with a torsion spring 15 % softer."""
    d = tmp_path_factory.mktemp("soft")
    k = 0.85 * synthetic.cfg.torsional_stiffness
    f = params_file(d / "soft.yaml", {"torsional_stiffness": k})
    return shadow_cli([str(synthetic.bag), "--params-file", str(f), "--out", str(d / "shadow")])


@pytest.fixture(scope="session")
def undescribed(synthetic: Synthetic, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The same run written without /rig/description (an older bag)."""
    bag = tmp_path_factory.mktemp("undescribed") / "run"
    rec = synthetic.record
    saved, rec.description = rec.description, None
    try:
        write_bag(rec, bag)
    finally:
        rec.description = saved
    return bag
