"""Warm the caches a node needs at start: numba kernels and the default ROM's modal basis.

Run by scripts/setup.sh so that the first node of a fresh machine starts as fast as later ones.
"""

from __future__ import annotations

import copy

from rollwing_ros.aeroelastic.config import load_config
from rollwing_ros.rig.rig import Rig
from rollwing_ros.rig.twin_config import twin_from_dict


def compile_kernels(rig: Rig) -> None:
    """Compile (or load from numba's cache) every kernel ``rig`` runs, by advancing a copy of it:
    the rig itself is untouched. A node calls this before it advertises anything, so that once
    its topics and services exist it answers at once (the first start of a fresh install compiles
    for about 17 s)."""
    copy.deepcopy(rig).advance(0.05)


def main() -> None:
    cfg = load_config("experimental_rig")
    for model in ("rom", "full"):
        twin = twin_from_dict({**cfg.extra.get("twin", {}), "aero_model": model})
        rig = Rig(cfg, twin)
        rig.set_airspeed(10.0)
        rig.advance(0.05)
    print("rollwing_ros: kernels compiled and modal basis cached")


if __name__ == "__main__":
    main()
