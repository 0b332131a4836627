"""Warm the caches a node needs at start: numba kernels and the default ROM's modal basis.

Run by scripts/setup.sh so that the first node of a fresh machine starts as fast as later ones.

numba's cache of a compiled function is invalidated when that function's own file changes, not
when a kernel it calls from another file does (rig/loop.py's run_until keeps an old
aeroelastic/kernels.py step inside it). So the set-up first drops every cached kernel of the
package when any file with a compiled kernel has changed since the last warm-up
(:func:`clear_stale_caches`).
"""

from __future__ import annotations

import copy
import hashlib
from pathlib import Path

import rollwing_ros
from rollwing_ros.aeroelastic.config import load_config
from rollwing_ros.rig.rig import Rig
from rollwing_ros.rig.twin_config import twin_from_dict


def compile_kernels(rig: Rig) -> None:
    """Compile (or load from numba's cache) every kernel ``rig`` runs, by advancing a copy of it:
    the rig itself is untouched. A node calls this before it advertises anything, so that once
    its topics and services exist it answers at once (the first start of a fresh install compiles
    for about 17 s)."""
    copy.deepcopy(rig).advance(0.05)


#: Where the package's compiled-kernel sources were last hashed (in its __pycache__).
STAMP = Path("__pycache__") / "numba_sources.sha256"


def kernel_sources_hash(root: Path) -> str:
    """SHA-256 over every Python file under ``root`` that compiles a kernel (has ``@njit``)."""
    h = hashlib.sha256()
    for f in sorted(root.rglob("*.py")):
        text = f.read_bytes()
        if b"@njit" in text:
            h.update(str(f.relative_to(root)).encode() + b"\0" + text)
    return h.hexdigest()


def clear_stale_caches(root: Path | None = None) -> int:
    """Delete numba's cache files (``*.nbi``, ``*.nbc``) under ``root`` (the package) if a kernel
    source changed since the last call; returns how many were deleted."""
    root = Path(rollwing_ros.__file__).parent if root is None else root
    digest = kernel_sources_hash(root)
    stamp = root / STAMP
    if stamp.is_file() and stamp.read_text().strip() == digest:
        return 0
    gone = 0
    for pattern in ("*.nbi", "*.nbc"):
        for f in root.rglob(pattern):
            f.unlink(missing_ok=True)
            gone += 1
    try:
        stamp.parent.mkdir(exist_ok=True)
        stamp.write_text(digest + "\n")
    except OSError:
        pass  # (a read-only install: numba cannot cache there either)
    return gone


def main() -> None:
    gone = clear_stale_caches()
    if gone:
        print(f"rollwing_ros: a kernel source changed: {gone} cached kernel files dropped")
    cfg = load_config("experimental_rig")
    for model in ("rom", "full"):
        twin = twin_from_dict({**cfg.extra.get("twin", {}), "aero_model": model})
        rig = Rig(cfg, twin)
        rig.set_airspeed(10.0)
        rig.advance(0.05)
    print("rollwing_ros: kernels compiled and modal basis cached")


if __name__ == "__main__":
    main()
