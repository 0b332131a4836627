"""Fixtures of the calibration tests: the experimental rig's stick model and starting values."""

from __future__ import annotations

import pytest

from rollwing_ros.aeroelastic.config import RigConfig, load_config
from rollwing_ros.calibration.stick_model import StickModel, starting_point
from rollwing_ros.rig.twin_config import twin_from_dict


@pytest.fixture(scope="session")
def cfg() -> RigConfig:
    return load_config("experimental_rig")


@pytest.fixture(scope="session")
def model(cfg) -> StickModel:
    return StickModel(cfg)


@pytest.fixture(scope="session")
def start(cfg, model) -> dict[str, float]:
    return starting_point(model, cfg, twin_from_dict(cfg.extra["twin"]))
