"""Reproduce the paper's numbers and figures from the physics core.

Usage: ``python -m rollwing_ros.reproduce --out DIR`` writes DIR/reproduction.json,
DIR/REPRODUCTION.md and the PNG figures (rollwing_ros.validation.reproduction).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from rollwing_ros.calibration.forms import FORMS
from rollwing_ros.validation.reproduction import write_reproduction


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point."""
    ap = argparse.ArgumentParser(prog="python -m rollwing_ros.reproduce", description=__doc__)
    ap.add_argument("--out", type=Path, default=Path("reproduction"), help="output directory")
    ap.add_argument(
        "--forms",
        default=None,
        help="model forms to cross-validate, comma separated (default: every form of "
        "rollwing_ros.calibration.forms; the study takes about 10 minutes on two cores)",
    )
    ap.add_argument(
        "--steps", type=int, default=None, help="MCMC steps per walker in the calibration study"
    )
    args = ap.parse_args(argv)
    forms = None if args.forms is None else [f for f in args.forms.split(",") if f]
    unknown = [f for f in forms or [] if f not in FORMS]
    if unknown or forms == []:
        print(
            f"reproduce: --forms: unknown {', '.join(unknown) or '(none given)'}", file=sys.stderr
        )
        return 2
    out: Path = args.out
    t0 = time.perf_counter()

    def log(msg: str) -> None:
        print(f"[{time.perf_counter() - t0:6.1f} s] {msg}", flush=True)

    figs = write_reproduction(out, log, forms, args.steps)
    log(f"wrote {out / 'reproduction.json'}, {out / 'REPRODUCTION.md'} and {len(figs)} figures")
    return 0


if __name__ == "__main__":
    sys.exit(main())
