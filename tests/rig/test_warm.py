"""Warming the kernels on a copy of a rig leaves the rig itself untouched."""

from __future__ import annotations

import numpy as np

from rollwing_ros.aeroelastic.config import load_config
from rollwing_ros.rig.rig import Rig
from rollwing_ros.rig.twin_config import twin_from_dict
from rollwing_ros.rig.warm import compile_kernels


def test_compile_kernels_leaves_the_rig_as_it_was() -> None:
    cfg = load_config("experimental_rig")
    twin = twin_from_dict(cfg.extra.get("twin", {}))
    warmed, fresh = Rig(cfg, twin, seed=3), Rig(cfg, twin, seed=3)
    compile_kernels(warmed)
    assert warmed.time == 0.0
    for rig in (warmed, fresh):
        rig.set_airspeed(12.0)
    a, b = warmed.advance(0.3), fresh.advance(0.3)
    assert warmed.time == fresh.time
    assert np.array_equal(a.roll_rate, b.roll_rate) and np.array_equal(a.adc_code, b.adc_code)
