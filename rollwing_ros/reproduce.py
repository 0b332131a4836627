"""Reproduce the paper's numbers and figures from the physics core.

Usage: ``python -m rollwing_ros.reproduce --out DIR`` writes DIR/reproduction.json,
DIR/REPRODUCTION.md and the PNG figures (rollwing_ros.validation.reproduction).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from rollwing_ros.validation.reproduction import write_reproduction


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point."""
    ap = argparse.ArgumentParser(prog="python -m rollwing_ros.reproduce", description=__doc__)
    ap.add_argument("--out", type=Path, default=Path("reproduction"), help="output directory")
    args = ap.parse_args(argv)
    out: Path = args.out
    t0 = time.perf_counter()

    def log(msg: str) -> None:
        print(f"[{time.perf_counter() - t0:6.1f} s] {msg}", flush=True)

    figs = write_reproduction(out, log)
    log(f"wrote {out / 'reproduction.json'}, {out / 'REPRODUCTION.md'} and {len(figs)} figures")
    return 0


if __name__ == "__main__":
    sys.exit(main())
