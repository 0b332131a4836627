"""Shadow replay of one bag: the twin driven by the bag's own commands, in lock-step with its time.

1. Read the bag (rollwing_ros.bag.columns); it needs /r30a, /tunnel/state and at
   least one tunnel or surfaces command.
2. Build the twin it was recorded with: ``/rig/description`` (the first one; later ones, if the
   parameters changed during the run, are counted and named but not applied), the params file on
   top (rollwing_ros.shadow_replay.params). Without a description: the default configuration, the
   R30A rate from the sample spacing, the origin of the stamps estimated as the first R30A stamp
   less one sample period (the twin samples at k / rate from t = 0), and the parameters said to
   be *assumed*.
3. Place every command at its application time (rollwing_ros.shadow_replay.commands), with the
   spring lock changes and the safety events; the state the bag starts in (spring, surfaces,
   setpoint) is set at its start.
4. Run the twin from rest at t = 0 (unrecorded up to the bag's start) to the bag's end
   (rollwing_ros.shadow_replay.run.LockStep), recording from the bag's start: every R30A sample,
   state at the bag's state stamps (thinned to one per :data:`STATE_SPACING` s, the exact stamps
   kept) and on every change.
5. Residuals (rollwing_ros.shadow_replay.residuals) and the outputs
   (rollwing_ros.shadow_replay.report): shadow.json, shadow.md, shadow.png/.svg and the shadow's own
   bag in ``<out>/twin``.
"""

from __future__ import annotations

import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from rollwing_ros.bag.columns import Recording, read_recording
from rollwing_ros.bag.reader import BagError
from rollwing_ros.shadow_replay import params as pm
from rollwing_ros.shadow_replay import residuals as rs
from rollwing_ros.shadow_replay.commands import (
    NS,
    SPRING,
    SURFACES,
    TUNNEL,
    Command,
    schedule_from,
)
from rollwing_ros.shadow_replay.figure import draw
from rollwing_ros.shadow_replay.report import write_reports
from rollwing_ros.shadow_replay.run import TOLERANCE, LockStep, TwinRecord, stamp_ns
from rollwing_ros.shadow_replay.twin_bag import BackgroundBagSink

#: The shadow records state at the bag's state stamps at most once per this many s of sim time.
STATE_SPACING = 0.05
#: Averaging window (s) and stuck threshold (rad/s) of the steady points (compare's defaults).
WINDOW = 1.0
STUCK_THRESHOLD = 0.05


@dataclass
class Shadow:
    """A finished shadow replay: the result (as written to shadow.json) and the record."""

    result: dict[str, Any]
    record: TwinRecord
    out: Path
    paths: dict[str, Path] = field(default_factory=dict)

    @property
    def departs(self) -> bool:
        return bool(self.result["verdict"]["departs"])


def default_out(bag: str | Path) -> Path:
    """``<bag>/shadow`` for a bag directory, ``<dir>/shadow`` beside a single .mcap file."""
    p = Path(bag)
    return p / "shadow" if p.is_dir() else p.parent / "shadow"


def sample_period_ns(stamps: np.ndarray) -> int:
    """The R30A sample period (ns): the median spacing of consecutive stamps."""
    d = np.diff(stamps)
    d = d[d > 0]
    if d.shape[0] == 0:
        raise pm.ShadowInputError("the bag's /r30a has fewer than two distinct stamps")
    return int(np.median(d))


def thin(stamps_s: np.ndarray, spacing: float) -> np.ndarray:
    """Stamps (sorted) at least ``spacing`` apart, the first kept, each an original stamp."""
    out: list[float] = []
    last = -np.inf
    for t in stamps_s.tolist():
        if t - last >= spacing - 1e-9:
            out.append(t)
            last = t
    return np.array(out)


def _require(rec: Recording) -> None:
    missing = [t for t in ("/r30a", "/tunnel/state") if len(rec.stream(t)) == 0]
    if missing:
        have = ", ".join(sorted(rec.counts)) or "nothing readable"
        raise pm.ShadowInputError(
            f"{rec.path}: no {' and no '.join(missing)} in the bag (it has {have}): not a run "
            "of the twin that can be shadowed"
        )
    if not rec.topic("/tunnel/command") and not rec.topic("/surfaces/command"):
        raise pm.ShadowInputError(
            f"{rec.path}: no /tunnel/command or /surfaces/command in the bag: nothing to replay"
        )


def _descriptions(rec: Recording) -> tuple[pm.Description | None, list[str]]:
    """The first description, and notes on later ones (parameters that changed)."""
    texts = [str(m.data) for _, m in rec.topic("/rig/description")]
    if not texts:
        return None, []
    first = pm.parse_description(texts[0])
    notes = []
    for i, text in enumerate(texts[1:], start=2):
        try:
            later = pm.parse_description(text)
        except pm.ShadowInputError as err:
            notes.append(f"description {i} not read: {err}")
            continue
        changed = sorted(
            k
            for k in set(first.parameters) | set(later.parameters)
            if first.parameters.get(k) != later.parameters.get(k)
        )
        if changed or later.config != first.config:
            notes.append(
                f"description {i} changes {', '.join(changed) or 'the configuration'}: NOT "
                "applied (the shadow runs the first description's parameters throughout)"
            )
    return first, notes


def _initial(rec: Recording, setup: pm.TwinSetup, t0: float) -> tuple[list[Command], list[str]]:
    """Commands that put the rig in the state the bag starts in, at ``t0``."""
    out: list[Command] = []
    notes: list[str] = []
    wing, tunnel = rec.stream("/wing/state"), rec.stream("/tunnel/state")
    if len(wing):
        locked = bool(wing["spring_locked"][0])
        if locked != setup.cfg.spring_locked:
            out.append(Command(t0, SPRING, (locked,)))
        te, le = float(wing["eta_te"][0]), float(wing["eta_le"][0])
        if (te, le) != (setup.cfg.eta_te, setup.cfg.eta_le):
            out.append(Command(t0, SURFACES, (te, le)))
    setpoint, airspeed = float(tunnel["airspeed_setpoint"][0]), float(tunnel["airspeed"][0])
    if setpoint > 0.0:
        out.append(Command(t0, TUNNEL, (setpoint,)))
    if airspeed > setup.twin.min_aero_speed:
        notes.append(
            f"the bag starts with the tunnel at U = {airspeed:.2f} m/s: the shadow starts from "
            "rest, so its first seconds differ"
        )
    return out, notes


def _clear(out: Path) -> None:
    """Remove a previous shadow's bag in ``out/twin`` (only a bag: metadata.yaml and .mcap)."""
    twin = out / "twin"
    if not twin.exists():
        return
    files = list(twin.iterdir())
    if all(
        f.is_file() and (f.suffix == ".mcap" or f.name.startswith("metadata.yaml")) for f in files
    ):
        shutil.rmtree(twin)
    else:
        raise pm.ShadowInputError(f"{twin} exists and holds more than a bag: not overwriting it")


def shadow(
    bag: str | Path,
    params_file: str | Path | None = None,
    out: str | Path | None = None,
    seed: int | None = None,
    twin_bag: bool = True,
) -> Shadow:
    """Shadow ``bag`` and write every output (module docstring); ShadowInputError for bad input
    (nothing is written then), OSError if an output cannot be written. ``twin_bag=False``
    leaves out the shadow's own bag (the residuals are the same; writing a million R30A messages
    is the larger part of the wall time on a busy 2-core machine)."""
    wall0 = time.perf_counter()
    try:
        rec = read_recording(bag)
    except BagError as err:
        raise pm.ShadowInputError(str(err)) from err
    _require(rec)
    read_s = time.perf_counter() - wall0
    desc, notes = _descriptions(rec)
    r30a, tunnel, wing = rec.stream("/r30a"), rec.stream("/tunnel/state"), rec.stream("/wing/state")
    period_ns = sample_period_ns(r30a.stamp_ns)
    rate = round(NS / period_ns, 3)
    overrides = pm.read_params_file(params_file) if params_file is not None else {}
    setup = pm.setup(desc, overrides, seed, r30a_rate=rate)
    if desc is not None and desc.origin is not None:
        origin = desc.origin
        origin_ns = int(stamp_ns(origin)[0])  # rounded as the stamps are
        origin_estimated = False
    else:
        origin_ns = int(r30a.stamp_ns[0]) - period_ns
        origin = origin_ns / NS
        origin_estimated = True
    twin_rate = setup.twin.r30a.sample_rate
    if abs(twin_rate - rate) > 0.01 * rate:
        notes.append(
            f"the twin's R30A rate {twin_rate:g} Hz differs from the bag's sample spacing "
            f"({rate:g} Hz): roll-rate samples will not pair"
        )
    schedule = schedule_from(rec, origin_ns, use_change_points=not setup.assumed)
    notes += schedule.notes
    dense = [s for s in (r30a, tunnel, wing) if len(s)]
    start_ns = min(int(s.stamp_ns[0]) for s in dense)
    end_ns = max(int(s.stamp_ns[-1]) for s in dense)
    t0, t1 = (start_ns - origin_ns) / NS, (end_ns - origin_ns) / NS
    if t0 < -TOLERANCE:
        raise pm.ShadowInputError(
            f"the bag starts {-t0:.3f} s before its origin of stamps ({origin} s): the "
            "description's origin does not fit this bag"
        )
    initial, more = _initial(rec, setup, t0)
    notes += more
    state_ns = np.unique(np.concatenate([tunnel.stamp_ns, wing.stamp_ns]))
    stops = thin((state_ns - origin_ns) / NS, STATE_SPACING)
    described = yaml.safe_dump(
        pm.description_dict(
            setup.cfg,
            setup.twin,
            setup.seed,
            origin,
            1.0 / STATE_SPACING,
            setup.config,
        ),
        sort_keys=False,
    )
    # ------------------------------------------------------------ the twin, its bag meanwhile
    try:
        step = LockStep(setup.cfg, setup.twin, seed=setup.seed, origin=origin)
    except ValueError as err:  # ConfigError, CommandRejected and the dataclasses' checks
        raise pm.ShadowInputError(f"the twin cannot be built with these parameters: {err}") from err
    out_dir = Path(out) if out is not None else default_out(bag)
    out_dir.mkdir(parents=True, exist_ok=True)
    _clear(out_dir)
    sink = (
        BackgroundBagSink(out_dir / "twin", described, int(stamp_ns(origin + t0)[0]))
        if twin_bag
        else None
    )
    try:
        record = step.run(
            [*initial, *schedule.commands],
            stops,
            t1,
            record_from=t0,
            checks=schedule.checks,
            sink=sink,
        )
        record.description = described
        # ------------------------------------------------------------ residuals
        result, roll = _residuals(rec, record, setup, desc, schedule, initial, period_ns, origin)
        result["parameters"]["origin_estimated"] = origin_estimated
        result["notes"] = notes
        result["timing"] = {
            "sim_seconds": rs.finite(t1),
            "recorded_sim_seconds": rs.finite(t1 - t0),
            "read_wall_seconds": read_s,
            "twin_wall_seconds": record.wall_seconds,
        }
        title = f"shadow of {Path(str(bag)).name}" + (
            " (parameters assumed)" if setup.assumed else ""
        )
        t_fig = time.perf_counter()
        draw(roll, origin_ns, result["steady_points"]["points"], title, out_dir / "shadow.png")
        result["timing"]["figure_wall_seconds"] = time.perf_counter() - t_fig
    finally:
        t_bag = time.perf_counter()
        if sink is not None:
            sink.close()
    result["timing"]["bag_wait_wall_seconds"] = time.perf_counter() - t_bag
    wall = time.perf_counter() - wall0
    result["timing"]["wall_seconds"] = wall
    result["timing"]["ratio"] = (t1 - t0) / wall if wall > 0 else None
    sh = Shadow(result, record, out_dir)
    sh.paths = write_reports(result, out_dir)
    sh.paths.update(png=out_dir / "shadow.png", svg=out_dir / "shadow.svg")
    if twin_bag:
        sh.paths["bag"] = out_dir / "twin"
    return sh


def _residuals(
    rec: Recording,
    record: TwinRecord,
    setup: pm.TwinSetup,
    desc: pm.Description | None,
    schedule: Any,
    initial: list[Command],
    period_ns: int,
    origin: float,
) -> tuple[dict[str, Any], rs.Series]:
    """The result's body (parameters, commands, noise, residuals, speeds, verdict) and the
    roll-rate time history."""
    r30a, tunnel = rec.stream("/r30a"), rec.stream("/tunnel/state")
    pts_bag = rs.steady(rec.streams, WINDOW, STUCK_THRESHOLD)
    pts_shadow = rs.steady(record.streams, WINDOW, STUCK_THRESHOLD)
    sigma = rs.noise_level(pts_bag)
    truth = rs.truth_check(
        rs.steady_truth(rec.streams, WINDOW, STUCK_THRESHOLD),
        rs.steady_truth(record.streams, WINDOW, STUCK_THRESHOLD),
        sigma,
    )
    roll = rs.roll_rate_series(r30a, record.stream("/r30a"), period_ns / NS)
    speed = rs.airspeed_series(tunnel, record.stream("/tunnel/state"))
    rows = rs.point_rows(rs.pair_points(pts_bag, pts_shadow), sigma, origin)
    roll_stats = rs.stats(roll.residual)
    roll_stats["rms_over_noise"] = (
        rs.finite(roll_stats["rms"] / max(sigma, rs.SIGMA_FLOOR))
        if sigma is not None and roll_stats["rms"] is not None
        else None
    )
    point_res = [abs(r["residual"]) for r in rows if r["residual"] is not None]
    point_sig = [abs(r["residual_sigmas"]) for r in rows if r["residual_sigmas"] is not None]
    counts: dict[str, Any] = {k: v.as_dict() for k, v in schedule.counts.items()}
    outcomes = record.counts()
    for kind in (TUNNEL, SURFACES):
        counts[kind]["applied"] = outcomes.get(f"{kind}.applied", 0)
        counts[kind]["rejected"] = outcomes.get(f"{kind}.rejected", 0)
    rejected = [
        f"{a.command.kind} at t = {a.time:.3f} s ({a.command.controller or 'anonymous'} "
        f"#{a.command.sequence}): {a.outcome.removeprefix('rejected: ')}"
        for a in record.applied
        if a.outcome != "applied"
    ]
    return {
        "bag": str(rec.path),
        "problems": rec.problems,
        "parameters": {
            "assumed": setup.assumed,
            "config": setup.config,
            "seed": setup.seed,
            "origin": origin,
            "r30a_rate_bag": round(NS / period_ns, 3),
            "state_rate": desc.state_rate if desc is not None else None,
            "from": setup.sources,
            "values": setup.values,
        },
        "commands": {
            **counts,
            "events": schedule.events,
            "initial_state": [
                {"kind": c.kind, "values": list(c.values), "time": c.time} for c in initial
            ],
            "rejected_in_shadow": rejected[:50],
            "interlock": record.accounts,
        },
        "noise": {"roll_rate_std": rs.finite(sigma), "points": len(pts_bag)},
        "time_history": {"roll_rate": roll_stats, "airspeed": rs.stats(speed.residual)},
        "lock_step": rs.lock_step(tunnel, record.stream("/tunnel/state")),
        "steady_points": {
            "bag": len(pts_bag),
            "shadow": len(pts_shadow),
            "paired": sum(1 for r in rows if r["residual"] is not None),
            "max_abs_residual": rs.finite(max(point_res)) if point_res else None,
            "max_abs_residual_sigmas": rs.finite(max(point_sig)) if point_sig else None,
            "rms_residual": (
                rs.finite(float(np.sqrt(np.mean(np.square(point_res))))) if point_res else None
            ),
            "points": rows,
        },
        "true_roll_rate": truth,
        "speeds": rs.speeds(pts_bag, pts_shadow),
        "verdict": rs.verdict(rows, sigma, truth),
    }, roll
