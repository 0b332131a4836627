"""Warming the kernels on a copy of a rig leaves the rig itself untouched; the set-up's warm-up
drops numba's cached kernels when a kernel source changed (numba itself only notices a change in
the cached function's own file)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rollwing_ros.aeroelastic.config import load_config
from rollwing_ros.rig.rig import Rig
from rollwing_ros.rig.twin_config import twin_from_dict
from rollwing_ros.rig.warm import clear_stale_caches, compile_kernels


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


def test_cached_kernels_are_dropped_when_a_kernel_source_changes(tmp_path: Path) -> None:
    (tmp_path / "kernels.py").write_text("@njit\ndef f(x):\n    return x\n")
    (tmp_path / "plain.py").write_text("x = 1\n")
    cache = tmp_path / "__pycache__"
    cache.mkdir()
    for name in ("kernels.f-1.py311.nbi", "kernels.f-1.py311.1.nbc"):
        (cache / name).write_bytes(b"old")
    assert clear_stale_caches(tmp_path) == 2  # never hashed: whatever is cached may be stale
    (cache / "kernels.f-1.py311.nbi").write_bytes(b"new")
    assert clear_stale_caches(tmp_path) == 0  # nothing changed: kept
    (tmp_path / "plain.py").write_text("x = 2\n")
    assert clear_stale_caches(tmp_path) == 0  # not a kernel source
    assert (cache / "kernels.f-1.py311.nbi").exists()
    (tmp_path / "kernels.py").write_text("@njit\ndef f(x):\n    return 2 * x\n")
    assert clear_stale_caches(tmp_path) == 1
    assert not (cache / "kernels.f-1.py311.nbi").exists()
