"""Warm the caches a node needs at start: numba kernels and the default ROM's modal basis.

Run by scripts/setup.sh so that the first node of a fresh machine starts as fast as later ones.
"""

from __future__ import annotations

from rollwing_ros.aeroelastic.config import load_config
from rollwing_ros.rig.rig import Rig
from rollwing_ros.rig.twin_config import twin_from_dict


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
