"""Fixtures of the rig's tests."""

from __future__ import annotations

import pytest

from rollwing_ros.aeroelastic.config import RigConfig, load_config


@pytest.fixture(scope="module")
def cfg() -> RigConfig:
    return load_config("experimental_rig")
