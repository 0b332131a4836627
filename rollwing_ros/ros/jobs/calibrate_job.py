"""The calibrate command's work (python -m rollwing_ros.calibrate): the starting configuration
from the rig configuration and a params file (node parameter names, rollwing_ros.ros.nodes.rig_params),
the bags checked against it, the fit (rollwing_ros.calibration) and its outputs."""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Iterable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from rollwing_ros.aeroelastic.config import ConfigError, RigConfig, load_config
from rollwing_ros.calibration import output, prediction
from rollwing_ros.calibration.fit import FitResult
from rollwing_ros.calibration.forms import ModelForm, form
from rollwing_ros.calibration.measurements import MeasurementError, Run, read_run
from rollwing_ros.calibration.parameters import (
    PARAMETERS,
    parse_fit,
)
from rollwing_ros.calibration.posterior import Posterior
from rollwing_ros.calibration.prediction_figure import prediction_figure
from rollwing_ros.calibration.speeds import PAPER_SPEEDS, read_speeds
from rollwing_ros.calibration.stick_model import StickModel, starting_point
from rollwing_ros.config.params_file import ParamsFileError, read_params_file
from rollwing_ros.interfaces.rig_description import RigDescription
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
        check_description(run.name, run.description, config, values, fit)


def check_description(
    name: str,
    d: RigDescription | None,
    config: str,
    values: dict[str, Any],
    fit: tuple[str, ...],
) -> None:
    """:func:`check_bags` for one recording ``name`` with the description ``d`` (None: none
    recorded, nothing to check): CalibrationInputError when it is of another rig."""
    if d is None:
        return
    if Path(d.config).stem != Path(config).stem:
        raise CalibrationInputError(
            f"{name} was recorded with the rig configuration '{d.config}', not "
            f"'{config}': calibrate the bags of one rig at a time (or give --config)"
        )
    for key in MODEL_PARAMETERS:
        if key in fit or key not in d.parameters or key not in values:
            continue
        a, b = d.parameters[key], values[key]
        if isinstance(a, int | float) and isinstance(b, int | float):
            same = abs(float(a) - float(b)) <= 1e-9 * max(abs(float(a)), abs(float(b)), 1e-12)
        else:
            same = a == b
        if not same:
            raise CalibrationInputError(
                f"{name} was recorded with {key} = {a}, the configuration has {b}, and "
                f"{key} is not fitted: add it to --fit or give it with --params-file"
            )


#: The rig configuration when neither --config nor a bag's description names one.
DEFAULT_CONFIG = "experimental_rig"


def config_name(given: str | None, descriptions: Iterable[RigDescription | None]) -> str:
    """The configuration calibrate starts from: ``given`` (--config), else the first recorded
    description's, else DEFAULT_CONFIG."""
    return given or next((d.config for d in descriptions if d is not None), DEFAULT_CONFIG)


def chosen_form(name: str, fit: str | None, bags: bool) -> ModelForm:
    """The model form of --form (``auto``: by whether bags are given) with --fit's parameters
    in place of its own when given; ValueError naming the choices."""
    model_form = form(name, bags=bags)
    if fit is not None:
        model_form = replace(model_form, fit=parse_fit(fit))
    return model_form


@dataclass(frozen=True)
class CalibrationStart:
    """What a calibration starts from: the configuration with a params file on top, the stick
    model of its geometry, every identifiable parameter's starting value (``start``, by the
    names of calibration.parameters) and every node parameter's value (``values``: what a bag's
    description is checked against, :func:`check_description`)."""

    config: str
    cfg: RigConfig
    twin: TwinConfig
    model: StickModel
    start: dict[str, float]
    values: dict[str, Any]


def starting_configuration(config: str, params_file: str | Path | None = None) -> CalibrationStart:
    """calibrate's start from the configuration ``config`` and a ROS 2 params file (node
    parameter names; its ``config`` is ignored: the configuration is ``config``). Raises
    ConfigError or ParamsFileError naming what is wrong."""
    overrides = read_params_file(params_file) if params_file else {}
    overrides.pop("config", None)
    cfg, twin = configuration(config, overrides, str(params_file or config))
    model = StickModel(cfg)
    return CalibrationStart(
        config,
        cfg,
        twin,
        model,
        starting_point(model, cfg, twin),
        {**rig_params.defaults(cfg, twin)},
    )


def recorded_values(model: StickModel, runs: list[Run], config: str) -> dict[str, float] | None:
    """The parameters the (first) bag's twin had, resolved: for the report."""
    for run in runs:
        if run.description is not None:
            cfg, twin = configuration(config, run.description.parameters, run.name)
            return starting_point(model, cfg, twin)
    return None


def headline(res: FitResult, post: Posterior) -> str:
    parts = []
    for n in res.fitted:
        unit = PARAMETERS[n].unit
        lo, hi = post.interval(n)
        parts.append(f"{n} = {post.median(n):.4g} [{lo:.4g}, {hi:.4g}]{' ' + unit if unit else ''}")
    held = f"; held: {', '.join(res.held)}" if res.held else ""
    return "calibrated (median [95 % interval]) " + ("; ".join(parts) or "nothing") + held


def run(args: argparse.Namespace) -> int:
    """Do what the command line asks (see rollwing_ros.calibrate); the exit code."""
    t0 = time.perf_counter()
    try:
        if not args.bags and not args.speeds:
            raise CalibrationInputError("give at least one bag or --speeds")
        if not (args.window > 0.0 and args.stuck_threshold > 0.0):
            raise CalibrationInputError("--window and --stuck-threshold must be positive")
        if args.steps < 50:
            raise CalibrationInputError(f"--steps must be at least 50 (got {args.steps})")
        model_form = chosen_form(args.form, args.fit, bags=bool(args.bags))
        fit = model_form.fit
        runs = [read_run(b, args.window, args.stuck_threshold) for b in args.bags]
        speeds = None
        if args.speeds:
            speeds = PAPER_SPEEDS if args.speeds == "paper" else Path(args.speeds)
            runs += read_speeds(speeds, args.stop_above_start)
        names = [r.name for r in runs]
        fit_runs = names
        if args.fit_runs is not None:
            fit_runs = [n.strip() for n in args.fit_runs.split(",") if n.strip()]
            unknown = [n for n in fit_runs if n not in names]
            if unknown or not fit_runs:
                raise CalibrationInputError(
                    f"--fit-runs: no run named {', '.join(unknown) or '(none given)'}; "
                    f"the runs are {', '.join(names)}"
                )
        config = config_name(args.config, (r.description for r in runs))
        begin = starting_configuration(config, args.params_file)
        model, start = begin.model, begin.start
        check_bags(runs, config, begin.values, fit)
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
    fitted_runs = [r for r in runs if r.name in fit_runs]
    cal = prediction.calibrate_with_posterior(
        model, fitted_runs, start, model_form, args.steps, args.seed
    )
    res = cal.fit
    bag_names = [str(b) for b in args.bags]
    inputs: dict[str, Any] = {
        "bags": bag_names,
        "speeds": None if speeds is None else str(speeds),
        "config": config,
        "params_file": None if args.params_file is None else str(args.params_file),
        "fit": list(fit),
        "form": model_form.name,
        "stop_above_start": args.stop_above_start,
    }
    s = output.summary(model, fitted_runs, res, inputs, recorded, cal.posterior)
    s["fit_runs"] = fit_runs
    s["prediction"] = prediction.prediction_rows(model, cal, runs, fit_runs)
    s["curves"] = prediction.curves(model, cal, runs, fit_runs)
    s["readings"] = [why for run in runs for why in run.readings]
    if args.cross_validate:
        s["cross_validation"] = prediction.cross_validation(
            model, runs, start, model_form, args.steps, args.seed
        )
    header = (
        f"Calibrated by python -m rollwing_ros.calibrate ({', '.join(bag_names) or '-'}; "
        f"speeds {inputs['speeds'] or '-'}).\n"
        f"python -m rollwing_ros.sim_node --ros-args --params-file {args.out / 'calibration.yaml'}\n"
        f"python -m rollwing_ros.experiment --params-file {args.out / 'calibration.yaml'}"
    )
    values = {**res.values, **{n: cal.posterior.median(n) for n in res.fitted}}
    output.write(args.out, s, output.params_yaml(values, config, header))
    output.figure(model, fitted_runs, s, res.start, res.values, args.out / "calibration")
    prediction_figure(s, args.out / "prediction")
    if not args.quiet:
        print(f"{headline(res, cal.posterior)} ({time.perf_counter() - t0:.1f} s)")
        held = [r for r in s["prediction"] if r["held_out"]]
        if held:
            c = prediction.coverage(s["prediction"])
            print(
                f"predicted {len(held)} held-out events of "
                f"{', '.join(sorted({r['run'] for r in held}))}: RMS "
                f"{prediction.rms(held):.2f} m/s, {c['inside']}/{c['events']} inside their "
                "95 % prediction intervals"
            )
        if args.cross_validate:
            lo = s["cross_validation"]["leave_one_run_out"]
            print(
                f"cross-validation ({model_form.name}): leave-one-run-out RMS {lo['rms']:.2f} m/s"
                + "".join(f"; {f['name']}: {f['rms']:.2f}" for f in s["cross_validation"]["folds"])
            )
        for why in s["excluded"]:
            print(f"left out: {why}")
        for g in s["sign_groups"]:
            print(f"sign not measured ({g['points']} points, taken {g['sign']}): {g['cause']}")
        print(f"results in {args.out}")
    return 0
