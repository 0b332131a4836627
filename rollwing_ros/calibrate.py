"""Identify rig parameters from recorded runs and printed speeds:
``python -m rollwing_ros.calibrate [BAG ...] [--speeds FILE|paper] [--fit NAMES] --out DIR``.

Fits, by bounded least squares on the steady model with the stick rule (rollwing_ros.calibration;
no time marching) and then by MCMC (the posterior, with a model-discrepancy scale estimated beside
the parameters: rollwing_ros.calibration.posterior), the torsional stiffness, the breakaway and sliding friction moments and the
effectiveness factors of the trailing- and leading-edge surfaces (``--fit`` chooses; add
elastic_axis to fit it too) to the steady points of both branches of every bag and to their
start, stop and reversal-band speeds, and to the speeds of a speeds file (``--speeds paper``: the
paper's experiment, rollwing_ros/calibration/paper_speeds.yaml).

A model form (``--form``, rollwing_ros.calibration.forms) says which parameters and which friction
and aerodynamics; ``--fit-runs`` fits on some runs and predicts the others (calibration.json's
``prediction``: measured, predicted and the 95 % prediction interval of every event);
``--cross-validate`` adds every leave-one-run-out fold and the r = 0-only fold.

Writes in DIR: calibration.json (values, 95 % intervals, correlations, what the data cannot
separate and what was left out, before/after per point and per event), calibration.yaml (a ROS 2
params file: ``python -m rollwing_ros.sim_node --ros-args --params-file DIR/calibration.yaml``,
``python -m rollwing_ros.experiment --params-file DIR/calibration.yaml``), calibration.md and
calibration.png/.svg. Exit codes: 0 done; 2 bad input (named on stderr, no traceback).

The starting point is the rig configuration (``--config``, else the bags' /rig/description, else
experimental_rig) with ``--params-file`` on top; a bag recorded with another configuration, or
with a different value of a parameter that is not fitted, is refused.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from rollwing_ros.calibration.forms import AUTO, BAG_FORM, DEFAULT_FORM, FORMS
from rollwing_ros.calibration.parameters import DEFAULT_FIT
from rollwing_ros.calibration.speeds import STOP_READINGS
from rollwing_ros.ros.jobs.calibrate_job import run


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m rollwing_ros.calibrate",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("bags", nargs="*", type=Path, help="recorded runs (bag directories or .mcap)")
    ap.add_argument(
        "--speeds",
        default=None,
        metavar="FILE|paper",
        help="a speeds file (start, stop, band speeds per run); 'paper' for the paper's experiment",
    )
    ap.add_argument(
        "--fit",
        default=None,
        help="parameters to fit, comma separated, in place of the form's (the form's "
        f"default: {','.join(DEFAULT_FIT)} for breakaway_sliding; also elastic_axis)",
    )
    ap.add_argument(
        "--config",
        default=None,
        help="rig configuration (default: the bags', else experimental_rig)",
    )
    ap.add_argument(
        "--params-file", type=Path, default=None, help="ROS 2 params file: the starting values"
    )
    ap.add_argument("--window", type=float, default=1.0, help="steady-point averaging window, s")
    ap.add_argument(
        "--stuck-threshold", type=float, default=0.05, help="|p| below this is stuck, rad/s"
    )
    ap.add_argument(
        "--form",
        default=AUTO,
        help=f"model form (rollwing_ros.calibration.forms): {', '.join(FORMS)}; default: "
        f"{BAG_FORM} (the twin's law) with bags, else {DEFAULT_FORM} (chosen by cross-validation)",
    )
    ap.add_argument(
        "--fit-runs",
        default=None,
        metavar="RUN[,RUN]",
        help="fit on these runs only (bag names or the speeds file's run names) and predict "
        "every other run with 95 %% prediction intervals",
    )
    ap.add_argument(
        "--cross-validate",
        action="store_true",
        help="also every leave-one-run-out fold and the r = 0-only fold: RMS per fold and overall",
    )
    ap.add_argument(
        "--stop-above-start",
        choices=STOP_READINGS,
        default="band",
        help="a falling stop printed above the rising start (the paper's r = -1 at 19.1 m/s): "
        "the top of a falling stuck band (default) or the wing at rest for good (left out)",
    )
    ap.add_argument(
        "--steps", type=int, default=600, help="MCMC steps per walker (half are burn-in)"
    )
    ap.add_argument("--seed", type=int, default=0, help="seed of the MCMC and the draws")
    ap.add_argument("--out", type=Path, required=True, help="directory for the results")
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args(argv)
    return run(args)


if __name__ == "__main__":
    sys.exit(main())
