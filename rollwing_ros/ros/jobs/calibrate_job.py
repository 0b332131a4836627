"""The calibrate command's work (python -m rollwing_ros.calibrate): the starting configuration
from the rig configuration and a params file (node parameter names, rollwing_ros.ros.nodes.rig_params),
the bags checked against it, the fit (rollwing_ros.calibration) and its outputs."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

from rollwing_ros.aeroelastic.config import ConfigError, RigConfig, load_config
from rollwing_ros.calibration import output
from rollwing_ros.calibration.fit import FitResult, calibrate
from rollwing_ros.calibration.measurements import MeasurementError, Run, read_run
from rollwing_ros.calibration.parameters import (
    PARAMETERS,
    parse_fit,
)
from rollwing_ros.calibration.speeds import PAPER_SPEEDS, read_speeds
from rollwing_ros.calibration.stick_model import StickModel, starting_point
from rollwing_ros.config.params_file import ParamsFileError, read_params_file
from rollwing_ros.rig.twin_config import TwinConfig, twin_from_dict
from rollwing_ros.ros.nodes import rig_params

#: Parameters of the steady model besides the fitted ones: a bag recorded with another value of
#: one of these is of another rig.
MODEL_PARAMETERS = (
    *PARAMETERS,
    "air_density",
    "lattice.km",
    "lattice.kn",
    "friction.start_speed",
    "friction.stop_speed",
)


class CalibrationInputError(ValueError):
    """Input calibrate refuses; the message says which and why."""


def configuration(
    config: str, overrides: dict[str, Any], source: str
) -> tuple[RigConfig, TwinConfig]:
    cfg = load_config(config)
    twin = twin_from_dict(cfg.extra.get("twin"))
    rig_params.check_overrides(overrides, source)
    try:
        return rig_params.apply(cfg, twin, overrides)
    except (ValueError, TypeError) as err:
        raise ConfigError(f"{source}: {err}") from err


def check_bags(runs: list[Run], config: str, values: dict[str, Any], fit: tuple[str, ...]) -> None:
    """Refuse a bag of another rig configuration or with another value of an unfitted parameter."""
    for run in runs:
        d = run.description
        if d is None:
            continue
        if Path(d.config).stem != Path(config).stem:
            raise CalibrationInputError(
                f"{run.name} was recorded with the rig configuration '{d.config}', not "
                f"'{config}': calibrate the bags of one rig at a time (or give --config)"
            )
        for name in MODEL_PARAMETERS:
            if name in fit or name not in d.parameters or name not in values:
                continue
            a, b = d.parameters[name], values[name]
            if isinstance(a, int | float) and isinstance(b, int | float):
                same = abs(float(a) - float(b)) <= 1e-9 * max(abs(float(a)), abs(float(b)), 1e-12)
            else:
                same = a == b
            if not same:
                raise CalibrationInputError(
                    f"{run.name} was recorded with {name} = {a}, the configuration has {b}, and "
                    f"{name} is not fitted: add it to --fit or give it with --params-file"
                )


def recorded_values(model: StickModel, runs: list[Run], config: str) -> dict[str, float] | None:
    """The parameters the (first) bag's twin had, resolved: for the report."""
    for run in runs:
        if run.description is not None:
            cfg, twin = configuration(config, run.description.parameters, run.name)
            return starting_point(model, cfg, twin)
    return None


def headline(res: FitResult) -> str:
    parts = []
    for n in res.fitted:
        unit = PARAMETERS[n].unit
        parts.append(f"{n} = {res.values[n]:.4g} +- {res.ci95[n]:.2g}{' ' + unit if unit else ''}")
    held = f"; held: {', '.join(res.held)}" if res.held else ""
    return "calibrated " + ("; ".join(parts) or "nothing") + held


def run(args: argparse.Namespace) -> int:
    """Do what the command line asks (see rollwing_ros.calibrate); the exit code."""
    t0 = time.perf_counter()
    try:
        if not args.bags and not args.speeds:
            raise CalibrationInputError("give at least one bag or --speeds")
        if not (args.window > 0.0 and args.stuck_threshold > 0.0):
            raise CalibrationInputError("--window and --stuck-threshold must be positive")
        fit = parse_fit(args.fit)
        runs = [read_run(b, args.window, args.stuck_threshold) for b in args.bags]
        speeds = None
        if args.speeds:
            speeds = PAPER_SPEEDS if args.speeds == "paper" else Path(args.speeds)
            runs += read_speeds(speeds)
        config = args.config or next(
            (r.description.config for r in runs if r.description is not None), "experimental_rig"
        )
        overrides = read_params_file(args.params_file) if args.params_file else {}
        overrides.pop("config", None)
        cfg, twin = configuration(config, overrides, str(args.params_file or config))
        model = StickModel(cfg)
        start = starting_point(model, cfg, twin)
        check_bags(runs, config, {**rig_params.defaults(cfg, twin)}, fit)
        if not any(p.direction != 0 for r in runs for p in r.points) and not any(
            r.events for r in runs
        ):
            raise CalibrationInputError(
                "nothing to fit: no rolling steady point and no start or stop in the data"
            )
        recorded = recorded_values(model, runs, config)
    except (
        CalibrationInputError,
        MeasurementError,
        ConfigError,
        ParamsFileError,
        ValueError,
    ) as err:
        print(f"calibrate: {err}", file=sys.stderr)
        return 2
    res = calibrate(model, runs, start, fit)
    bag_names = [str(b) for b in args.bags]
    inputs: dict[str, Any] = {
        "bags": bag_names,
        "speeds": None if speeds is None else str(speeds),
        "config": config,
        "params_file": None if args.params_file is None else str(args.params_file),
        "fit": list(fit),
    }
    s = output.summary(model, runs, res, inputs, recorded)
    header = (
        f"Calibrated by python -m rollwing_ros.calibrate ({', '.join(bag_names) or '-'}; "
        f"speeds {inputs['speeds'] or '-'}).\n"
        f"python -m rollwing_ros.sim_node --ros-args --params-file {args.out / 'calibration.yaml'}\n"
        f"python -m rollwing_ros.experiment --params-file {args.out / 'calibration.yaml'}"
    )
    output.write(args.out, s, output.params_yaml(res.values, config, header))
    output.figure(model, runs, s, res.start, res.values, args.out / "calibration")
    if not args.quiet:
        print(f"{headline(res)} ({time.perf_counter() - t0:.1f} s)")
        for why in s["excluded"]:
            print(f"left out: {why}")
        for g in s["sign_groups"]:
            print(f"sign not measured ({g['points']} points, taken {g['sign']}): {g['cause']}")
        print(f"results in {args.out}")
    return 0
