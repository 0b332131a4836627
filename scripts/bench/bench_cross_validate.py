"""Benchmark of cross-validation on the paper's speeds (issue 23: under 2 minutes). Prints
medians; not a test.

Times the whole command ``python -m rollwing_ros.calibrate --speeds paper --cross-validate``
(in-process: the fit on every run, its posterior by MCMC, the prediction and its figure, then
every leave-one-run-out fold and the r = 0-only fold, each a fit and a posterior) for the default
model form, and prints each fold's RMS and the intervals' coverage from the last run.

Usage: python scripts/bench/bench_cross_validate.py [--form FORM] [--repeats N] [--steps N]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import tempfile
from pathlib import Path

from timing import figure, measure

from rollwing_ros import calibrate
from rollwing_ros.calibration.forms import DEFAULT_FORM


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--form", default=DEFAULT_FORM)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--steps", type=int, default=600)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "cv"
        argv = ["--speeds", "paper", "--form", args.form, "--cross-validate"]
        argv += ["--steps", str(args.steps), "--out", str(out)]

        def once() -> None:
            with contextlib.redirect_stdout(io.StringIO()):
                assert calibrate.main(argv) == 0

        stats = measure(once, args.repeats)
        print(f"  calibrate --cross-validate ({args.form})  {stats.summary()}")
        s = json.loads((out / "calibration.json").read_text())
    cv = s["cross_validation"]
    for f in cv["folds"]:
        c = f["coverage"]
        print(
            f"  {f['name']:28s} RMS {f['rms']:.2f} m/s over {c['events']} held-out events, "
            f"{c['inside']} inside their 95 % intervals (mean half-width "
            f"{c['mean_half_width']:.2f} m/s); paper's theory on its band events "
            f"{f['theory_rms']:.2f} against {f['rms_where_theory']:.2f}"
        )
    lo = cv["leave_one_run_out"]
    figure(
        f"cross-validation of {args.form} on the paper's speeds: median "
        f"{stats.median:.1f} s (target < 120 s); leave-one-run-out RMS {lo['rms']:.2f} m/s "
        f"(paper's theory on the band events {lo['theory_rms']:.2f}, the twin there "
        f"{lo['rms_where_theory']:.2f})"
    )


if __name__ == "__main__":
    main()
