"""What a calibration fits to: runs, each a path of airspeeds with measured steady points and
measured events (the speeds where the wing started or stopped), from bags.

From a bag (rollwing_ros.analysis.steady_points): one steady point per setpoint plateau, in the
order taken, with the surfaces (/wing/state) and the spring at its window. A point rolls in the
sign of its mean roll rate, or is stuck (|mean| below the stuck threshold). Between two
consecutive points of different regimes lies an event: a start (stuck to rolling), a stop
(rolling to stuck), or both (rolling one way to rolling the other: the wing passed reversal
between them); the event is known to lie between the two speeds. Events are taken only within a
stretch of points at the same surfaces and spring (a gearing run changes the surfaces with the
speed: its roll rates are fitted, its events are not).

The sign of a roll rate is measured only up to a stop close to the R30A's peak
(rollwing_ros.calibration.direction): each such stop starts a new sign group, whose points have
their magnitudes measured and one common sign left to the fit (rollwing_ros.calibration.fit).

Weights (stated assumptions): a steady point's roll rate is good to 1 % (half the sweeps'
settling tolerance) or 0.02 rad/s, whichever is larger; an event known to lie in [a, b] is taken
at the middle with the standard deviation of a uniform distribution, (b - a)/sqrt(12), at least
0.05 m/s.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path as FilePath
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rollwing_ros.analysis.steady_points import plateau_points
from rollwing_ros.bag.columns import read_recording
from rollwing_ros.bag.reader import BagError
from rollwing_ros.calibration import direction as sign_rule
from rollwing_ros.calibration.stick_model import START, STOP, Path
from rollwing_ros.interfaces import rig_description
from rollwing_ros.interfaces.rig_description import DescriptionError, RigDescription
from rollwing_ros.sweep.summary import RISING, SteadyPoint

RATE_REL, RATE_ABS = 0.01, 0.02
EVENT_MIN_SIGMA = 0.05


class MeasurementError(ValueError):
    """Data that cannot be calibrated on; the message names the file and what is missing."""


@dataclass(frozen=True)
class MeasuredPoint:
    """A steady point: airspeed m/s, roll rate rad/s (paper sign), its weight, direction (0:
    stuck), surfaces rad, spring, branch, and its index on the run's path."""

    airspeed: float
    roll_rate: float
    sigma: float
    direction: int
    eta_te: float
    eta_le: float
    locked: bool
    branch: int
    index: int
    #: 0: the sign is measured; k > 0: after the k-th stop close to the R30A's peak, the sign
    #: common to the group is not (rollwing_ros.calibration.direction).
    sign_group: int = 0


@dataclass(frozen=True)
class MeasuredEvent:
    """A start or stop known to lie in [lo, hi] m/s, near path position ``position``."""

    kind: str
    lo: float
    hi: float
    position: float
    branch: int
    label: str
    #: Standard deviation, m/s (None: that of a uniform distribution over [lo, hi]).
    uncertainty: float | None = None

    @property
    def speed(self) -> float:
        return 0.5 * (self.lo + self.hi)

    @property
    def sigma(self) -> float:
        if self.uncertainty is not None:
            return self.uncertainty
        return max((self.hi - self.lo) / math.sqrt(12.0), EVENT_MIN_SIGMA)


@dataclass
class Run:
    """One path with what was measured along it."""

    name: str
    path: Path
    points: list[MeasuredPoint] = field(default_factory=list)
    events: list[MeasuredEvent] = field(default_factory=list)
    #: Measured values left out of the fit, each with the reason.
    excluded: list[str] = field(default_factory=list)
    #: How ambiguous measured values were read (calibration.speeds.read_as_band_top).
    readings: list[str] = field(default_factory=list)
    #: A theory's speed beside an event, by the event's label without the run name (a speeds
    #: file's ``theory``: the paper's own theory with friction); for comparison, never fitted.
    theory: dict[str, float] = field(default_factory=dict)
    #: The rig description the bag holds (None: none recorded, or not a bag).
    description: RigDescription | None = None
    #: Each sign group's cause, by group number (rollwing_ros.calibration.direction).
    sign_groups: dict[int, str] = field(default_factory=dict)


@dataclass(frozen=True)
class TunnelColumns:
    """/tunnel/state as columns: header stamps s, setpoints and airspeeds m/s."""

    stamp: NDArray[np.floating[Any]]
    setpoint: NDArray[np.floating[Any]]
    airspeed: NDArray[np.floating[Any]]


@dataclass(frozen=True)
class R30AColumns:
    """/r30a as columns: sample stamps s, roll rates rad/s as on the wire (REP 103, right wing
    down) and angles rad."""

    stamp: NDArray[np.floating[Any]]
    roll_rate: NDArray[np.floating[Any]]
    angle: NDArray[np.floating[Any]]


@dataclass(frozen=True)
class WingColumns:
    """/wing/state as columns: header stamps s, surface rotations rad and the spring."""

    stamp: NDArray[np.floating[Any]]
    eta_te: NDArray[np.floating[Any]]
    eta_le: NDArray[np.floating[Any]]
    spring_locked: NDArray[np.bool_]


def read_run(path: str | FilePath, window: float = 1.0, stuck_threshold: float = 0.05) -> Run:
    """The run a bag holds (read as columns, rollwing_ros.bag.columns, then
    :func:`run_from_columns`). Raises MeasurementError naming what is missing."""
    try:
        rec = read_recording(path)
    except BagError as err:
        raise MeasurementError(str(err)) from err
    tunnel, r30a, wing = rec.stream("/tunnel/state"), rec.stream("/r30a"), rec.stream("/wing/state")
    description = _description(rec.topic(rig_description.TOPIC), path)
    return run_from_columns(
        str(path),
        TunnelColumns(tunnel.stamp_ns * 1e-9, tunnel["airspeed_setpoint"], tunnel["airspeed"]),
        R30AColumns(r30a.stamp_ns * 1e-9, r30a["roll_rate"], r30a["angle"]),
        WingColumns(wing.stamp_ns * 1e-9, wing["eta_te"], wing["eta_le"], wing["spring_locked"]),
        description,
        window,
        stuck_threshold,
        sign_half_width=sign_rule.unknown_half_width(
            sign_rule.r30a_model(description, r30a.stamp_ns)
        ),
    )


def run_from_columns(
    name: str,
    tunnel: TunnelColumns,
    r30a: R30AColumns,
    wing: WingColumns,
    description: RigDescription | None,
    window: float = 1.0,
    stuck_threshold: float = 0.05,
    sign_half_width: float | None = None,
) -> Run:
    """The run of these measured columns (each stream in stamp order): the steady points
    (rollwing_ros.analysis.steady_points.plateau_points), the surfaces and spring at each, the
    sign groups, the path and the events. What a bag gives (:func:`read_run`) and what a live
    shadow has received so far (rollwing_ros.shadow_live.estimate) go through this one function.
    ``sign_half_width`` (rad): the R30A's ambiguous band about a peak plus its margin (None: from
    the description's R30A, or the defaults at the samples' rate). Raises MeasurementError naming
    ``name`` and what is missing."""
    for size, topic, why in (
        (tunnel.stamp.size, "/tunnel/state", "the tunnel's speed"),
        (r30a.stamp.size, "/r30a", "the roll rate"),
    ):
        if not size:
            raise MeasurementError(f"{name}: no {topic} in the bag: {why} is unknown")
    pts = plateau_points(
        tunnel.stamp,
        tunnel.setpoint,
        tunnel.airspeed,
        r30a.stamp,
        -r30a.roll_rate,  # REP 103 on the wire, the paper's sign here
        window,
        stuck_threshold,
    )
    if not pts:
        raise MeasurementError(
            f"{name}: no steady points (no setpoint held for {window:g} s with R30A samples)"
        )
    if not wing.stamp.size:
        raise MeasurementError(
            f"{name}: no /wing/state at the steady points: the surfaces are unknown"
        )
    t_w = wing.stamp
    surf, locked = [], []
    for p in pts:
        sel = (t_w > p.stamp - window) & (t_w <= p.stamp)
        if not np.any(sel):
            raise MeasurementError(
                f"{name}: no /wing/state in the window of the point at {p.airspeed:.2f} m/s: "
                "the surfaces are unknown"
            )
        surf.append((float(np.mean(wing.eta_te[sel])), float(np.mean(wing.eta_le[sel]))))
        i = max(int(np.searchsorted(t_w, p.stamp, side="right")) - 1, 0)
        locked.append(bool(wing.spring_locked[i]))
    direction = [0 if p.stuck else (1 if p.roll_rate > 0.0 else -1) for p in pts]
    half = sign_half_width
    if half is None:
        stamps_ns = np.asarray(np.round(r30a.stamp * 1e9), np.int64)
        half = sign_rule.unknown_half_width(sign_rule.r30a_model(description, stamps_ns))
    groups, causes = sign_groups(pts, direction, r30a.stamp, r30a.angle, half, window)
    path_, index = Path.through(
        [p.airspeed for p in pts], [a for a, _ in surf], [b for _, b in surf], locked
    )
    points = [
        MeasuredPoint(
            p.airspeed,
            p.roll_rate,
            max(RATE_REL * abs(p.roll_rate), RATE_ABS),
            d,
            a,
            b,
            lk,
            p.branch,
            i,
            g,
        )
        for p, (a, b), lk, d, i, g in zip(pts, surf, locked, direction, index, groups, strict=True)
    ]
    run = Run(name, path_, points, description=description, sign_groups=causes)
    run.events = _events(points)
    leave_out_conflicts(run)
    return run


def sign_groups(
    pts: list[SteadyPoint],
    direction: list[int],
    t_r: NDArray[np.floating[Any]],
    angle: NDArray[np.floating[Any]],
    half: float,
    window: float,
) -> tuple[list[int], dict[int, str]]:
    """Each point's sign group, and what started each group that has rolling points: a stuck
    point whose R30A angle (rad, the median over its window; samples at ``t_r`` s) lies within
    ``half`` (rollwing_ros.calibration.direction.unknown_half_width) of a peak."""
    groups, causes, group, pending = [], {}, 0, ""
    for p, d in zip(pts, direction, strict=True):
        if d != 0 and pending:
            causes[group] = pending
            pending = ""
        groups.append(group)
        if d == 0:
            sel = (t_r > p.stamp - window) & (t_r <= p.stamp)
            off = sign_rule.peak_distance(float(np.median(angle[sel])))
            if off < half and not pending:  # (the stuck points of one rest start one group)
                group, pending = (
                    group + 1,
                    f"the R30A came to rest {math.degrees(off):.2f} deg from the peak of its "
                    f"characteristic at the point at {p.airspeed:.2f} m/s (within "
                    f"{math.degrees(half):.2f} deg, where one channel cannot tell on which side "
                    "the wing stopped): the sign of the roll rates after it is fitted, "
                    "their magnitudes are measured",
                )
    return groups, causes


def _description(msgs: list[tuple[int, Any]], path: str | FilePath) -> RigDescription | None:
    if not msgs:
        return None
    try:
        return RigDescription.from_yaml(msgs[0][1].data)
    except DescriptionError as err:
        raise MeasurementError(f"{path}: {err}") from err


def leave_out_conflicts(run: Run) -> None:
    """Leave out a falling branch's last stop that the stick rule cannot reach: when the wing
    stays at rest from that stop down to the end of the run while on the rising branch it broke
    free from rest at a lower speed with the same surfaces and spring. At rest the rule decides by
    the airspeed alone, so no parameters give both; the conflict is reported, not fitted."""
    falling = [e for e in run.events if e.branch != RISING]
    if not falling or falling[-1].kind != STOP:
        return
    last = falling[-1]
    starts = [e for e in run.events if e.branch == RISING and e.kind == START and e.hi < last.lo]
    if not starts:
        return
    first = starts[0]
    run.events.remove(last)
    run.excluded.append(
        f"{run.name}: the falling stop at {last.speed:.2f} m/s lies above the rising start at "
        f"{first.speed:.2f} m/s: the wing at rest at {first.speed:.2f} m/s broke free on the way up "
        "but stayed at rest there on the way down. At rest the stick rule decides by the airspeed "
        "alone (same surfaces, same spring), so no parameters of the quasi-static model reach "
        "both; left out of the fit (a friction that changed between the two branches, or a "
        "dynamic effect, would explain it)"
    )


def _same_setting(a: MeasuredPoint, b: MeasuredPoint) -> bool:
    return (
        abs(a.eta_te - b.eta_te) < 1e-6 and abs(a.eta_le - b.eta_le) < 1e-6 and a.locked == b.locked
    )


def _events(points: list[MeasuredPoint]) -> list[MeasuredEvent]:
    out = []
    first = points[0]
    if first.direction != 0:
        # rolling at the first point: it started on the way up from rest
        out.append(
            MeasuredEvent(
                START,
                0.5,
                first.airspeed,
                first.index / 2,
                first.branch,
                "start before the first point",
            )
        )
    for a, b in itertools.pairwise(points):
        if a.direction == b.direction or not _same_setting(a, b):
            continue
        lo, hi = sorted((a.airspeed, b.airspeed))
        pos = 0.5 * (a.index + b.index)
        where = f"between {a.airspeed:.2f} and {b.airspeed:.2f} m/s"
        if a.direction != 0:
            out.append(MeasuredEvent(STOP, lo, hi, pos, b.branch, f"stop {where}"))
        if b.direction != 0:
            out.append(MeasuredEvent(START, lo, hi, pos, b.branch, f"start {where}"))
    return out


def branch_name(branch: int) -> str:
    return "rising" if branch == RISING else "falling"
