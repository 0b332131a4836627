"""Ramp profiles (YAML): the tunnel speeds up and then down, with settle rules.

The shipped profiles are package data in ``rollwing_ros/profiles/`` (:func:`shipped_profiles`);
``load_profile("r0_flexible")`` takes one of them by name, ``load_profile("my/ramp.yaml")`` a
user's own file.

Schema (units stated on every dimensional value)::

    name: r0_flexible
    eta_te: {value: 5.0, unit: deg}
    gearing_ratio: 0.0                 # r = eta_le / eta_te
    spring_locked: false
    up: {start: 4.0, stop: 30.0, step: 0.5}     # m/s
    down: {start: 30.0, stop: 3.0, step: 0.5}   # m/s
    settle: {tolerance: 0.02, window: 2.0, dwell: 2.0, max_wait: 30.0, speed_tolerance: 0.05}
    stuck_threshold: 0.05              # rad/s: |mean roll rate| below this counts as stuck
    repeats: 1
    command_surfaces: true             # false: another node (the gearing node) sets the surfaces

Values are typed: a flag must be YAML's ``true`` or ``false`` (``"false"`` in quotes is a string,
refused), a number a finite number (``.nan`` and ``.inf`` are refused), ``repeats`` a whole number
of at least 1, and an unknown key is refused (with the nearest known one); ``up`` and ``down`` are
required, and a ramp's ``start``, ``stop`` and ``step`` too. Each error is a :class:`ProfileError`
(a ValueError) that names the file, the key (``up.step``) and what the key must be, so that every
command that loads a profile says it in one line and exits 2.

A profile is bounded as it loads: each branch, and the whole run ((up + down) x repeats), has at
most :data:`MAX_POINTS` points, counted from start/stop/step before any list is built, so a typo such
as ``step: 1e-9`` is refused at once instead of filling memory. Whether a valid profile fits a
particular rig (top speed, deflection limit, sample rates) is :mod:`rollwing_ros.sweep.plan`'s
check.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rollwing_ros.aeroelastic.units import to_si
from rollwing_ros.config.yamlfile import boolean, integer, mapping, number, read_mapping, resolve

#: The shipped profiles (package data, installed with the package).
PROFILE_DIR = Path(__file__).resolve().parents[1] / "profiles"

#: Most points a profile may have, in each branch and in total ((up + down) x repeats). The paper's
#: sweeps have 57 + 58 points (0.5 m/s steps, 4..32..3 m/s); 2000 is 17 such sweeps, hours of
#: tunnel time even at the shortest settle rule (a point takes at least dwell + window + the
#: tunnel's travel, a few s), and well under a megabyte in memory. More is a typo, not a test.
MAX_POINTS = 2000

#: The loader's sanity range of a speed, m/s (the rig's own top speed is checked by
#: rollwing_ros.sweep.plan against the rig configuration).
MAX_PROFILE_SPEED = 100.0


#: The loader's range of the gearing ratio r = eta_le / eta_te: the sim node's parameter range
#: (rollwing_ros.ros.nodes.rig_params, gearing_ratio); the paper's tests use -1, 0 and 1.
MAX_GEARING_RATIO = 10.0

#: The keys a profile may have (any other is a typo that would otherwise be ignored).
KEYS = frozenset(
    {
        "name",
        "eta_te",
        "gearing_ratio",
        "spring_locked",
        "up",
        "down",
        "settle",
        "stuck_threshold",
        "repeats",
        "command_surfaces",
    }
)


class ProfileError(ValueError):
    """A ramp profile that cannot be run; the message names the file and the problem."""


#: The keys of a ramp given as {start, stop, step}, in that order.
RAMP_KEYS = ("start", "stop", "step")

#: What a speed and an angle may be written as: (units, the first one a bare number's; the words
#: an error says of it).
SPEED = (("m/s",), "a speed: a number in m/s or {value: X, unit: m/s}")
ANGLE = (("rad", "deg"), "an angle: a number in rad or {value: X, unit: deg or rad}")


def _hint(unknown: set[Any], known: Any) -> str:
    """A hint such as "; did you mean 'up'?" for an unknown key close to a known one, else ""."""
    for key in sorted(map(str, unknown)):
        near = difflib.get_close_matches(key, list(known), n=1)
        if near:
            return f"; did you mean {near[0]!r} for {key!r}?"
    return ""


def quantity(
    raw: dict[str, Any],
    key: str,
    kind: tuple[tuple[str, ...], str],
    default: Any = None,
    where: str = "",
) -> float:
    """``raw[key]`` (``default`` if absent and not None) in SI: a bare number in the first unit of
    ``kind`` or ``{value, unit}``; missing or of another form it is a ProfileError naming
    ``where`` + ``key`` and what it must be (``kind``'s words)."""
    units, words = kind
    if key not in raw and default is None:
        raise ProfileError(f"{where}{key} is missing; expected {words}")
    value = raw.get(key, default)
    try:
        return to_si(value, units)
    except ValueError as err:
        raise ProfileError(f"{where}{key}: {err}; expected {words}") from err


@dataclass(frozen=True)
class SettleRule:
    """When a point is steady: after ``dwell`` s at speed, the roll rate over the last ``window`` s
    has a standard deviation below ``tolerance`` (rad/s) and its trend would move it by less than
    ``tolerance`` over ``horizon`` s; a point not steady after ``max_wait`` s is taken as it is and
    flagged."""

    tolerance: float = 0.02
    horizon: float = 5.0
    window: float = 2.0
    dwell: float = 2.0
    max_wait: float = 30.0
    speed_tolerance: float = 0.05


@dataclass(frozen=True)
class RampProfile:
    """A whole tunnel test of one control-surface setting."""

    name: str
    eta_te: float
    gearing_ratio: float
    spring_locked: bool
    up: tuple[float, ...]
    down: tuple[float, ...]
    settle: SettleRule
    stuck_threshold: float
    repeats: int
    command_surfaces: bool = True

    @property
    def eta_le(self) -> float:
        return self.gearing_ratio * self.eta_te

    def points(self) -> list[tuple[int, float]]:
        """(branch, speed) in order: 0 rising, 1 falling, repeated."""
        one = [(0, u) for u in self.up] + [(1, u) for u in self.down]
        return one * self.repeats


def _ramp_count(start: float, stop: float, step: float, what: str) -> int:
    """The number of points of a {start, stop, step} ramp, m/s; refused above MAX_POINTS before any
    list exists (counted in floating point: a huge count costs nothing)."""
    if not step > 0.0:
        raise ProfileError(f"{what}.step must be positive (got {step})")
    steps = abs(stop - start) / step + 1e-9
    if not steps < MAX_POINTS:  # floor(steps) + 1 points > MAX_POINTS
        shown = f"{math.floor(steps) + 1:d}" if math.isfinite(steps) else "infinitely many"
        raise ProfileError(
            f"{what}: {shown} points (start {start:g} m/s, stop {stop:g} m/s, step {step:g} m/s) "
            f"exceeds the limit of {MAX_POINTS} points"
        )
    return math.floor(steps) + 1


def _speeds(d: Any, what: str) -> tuple[float, ...]:
    """The speeds of one branch (m/s): a list, or {start, stop, step} (stop included when a whole
    number of steps away). At most MAX_POINTS, checked before the speeds are built."""
    if isinstance(d, list):
        if len(d) > MAX_POINTS:
            raise ProfileError(
                f"{what}: {len(d)} speeds listed exceeds the limit of {MAX_POINTS} points"
            )
        vals = [
            number({f"{what}[{i}]": v}, f"{what}[{i}]", 0.0, ProfileError) for i, v in enumerate(d)
        ]
    elif isinstance(d, dict):
        unknown = set(d) - set(RAMP_KEYS)
        if unknown:
            raise ProfileError(
                f"{what}: unknown keys {sorted(map(str, unknown))} (a ramp has "
                f"{', '.join(RAMP_KEYS)}){_hint(unknown, RAMP_KEYS)}"
            )
        start, stop, step = (quantity(d, k, SPEED, where=f"{what}.") for k in RAMP_KEYS)
        n = _ramp_count(start, stop, step, what)
        sign = 1.0 if stop >= start else -1.0
        vals = [start + sign * step * i for i in range(n)]
    else:
        raise ProfileError(f"{what} must be a list of speeds or {{start, stop, step}} (got {d!r})")
    if not vals:
        raise ProfileError(f"{what} has no speeds")
    for v in vals:
        if not (math.isfinite(v) and 0.0 <= v <= MAX_PROFILE_SPEED):
            raise ProfileError(f"{what}: speed {v} m/s is outside 0..{MAX_PROFILE_SPEED:g} m/s")
    return tuple(float(np.round(v, 6)) for v in vals)


def _check_total(prof: RampProfile) -> None:
    """(up + down) x repeats points at most MAX_POINTS (repeats >= 1)."""
    if prof.repeats < 1:
        raise ProfileError(f"repeats must be >= 1 (got {prof.repeats})")
    per_pass = len(prof.up) + len(prof.down)
    total = per_pass * prof.repeats
    if total > MAX_POINTS:
        raise ProfileError(
            f"points: (up {len(prof.up)} + down {len(prof.down)}) x repeats {prof.repeats} = "
            f"{total} exceeds the limit of {MAX_POINTS} points"
        )


def shipped_profiles() -> list[str]:
    """The names of the shipped profiles, sorted."""
    return sorted(f.stem for f in PROFILE_DIR.glob("*.yaml"))


def profile_path(name_or_path: str | Path) -> Path:
    """The file of a profile: a bare name (no suffix, no directory) is a shipped profile, anything
    else a path.

    Raises:
        ProfileError: for a name that is not shipped (listing those that are).
    """
    p = resolve(name_or_path, PROFILE_DIR)
    if p.parent == PROFILE_DIR and not p.exists():
        raise ProfileError(
            f"no shipped profile {Path(name_or_path).name!r}; shipped: "
            f"{', '.join(shipped_profiles())} (or give the path of a YAML file)"
        )
    return p


def load_profile(path: str | Path) -> RampProfile:
    """Load and validate a ramp profile: a shipped one by name, or a file by its path.

    Raises:
        ProfileError: naming the file and what is wrong.
    """
    p = profile_path(path)
    raw = read_mapping(p, ProfileError)
    try:
        unknown = set(raw) - KEYS
        if unknown:
            raise ProfileError(
                f"unknown keys {sorted(map(str, unknown))} (a profile has {sorted(KEYS)})"
                f"{_hint(unknown, KEYS)}"
            )
        s = mapping(raw, "settle", ProfileError)
        unknown = set(s) - set(SettleRule.__dataclass_fields__)
        if unknown:
            known = list(SettleRule.__dataclass_fields__)
            raise ProfileError(
                f"settle: unknown keys {sorted(map(str, unknown))} (settle has "
                f"{', '.join(known)}){_hint(unknown, known)}"
            )
        settle = SettleRule(
            **{k: number(s, k, 0.0, ProfileError, positive=True, where="settle.") for k in s}
        )
        name = raw.get("name", p.stem)
        if not isinstance(name, str):
            raise ProfileError(f"name must be a string (got {name!r})")
        for branch in ("up", "down"):
            if branch not in raw:
                raise ProfileError(
                    f"{branch} is missing (a list of speeds or {{start, stop, step}})"
                )
        prof = RampProfile(
            name=name,
            eta_te=quantity(raw, "eta_te", ANGLE, {"value": 5.0, "unit": "deg"}),
            gearing_ratio=number(
                raw, "gearing_ratio", 0.0, ProfileError, -MAX_GEARING_RATIO, MAX_GEARING_RATIO
            ),
            spring_locked=boolean(raw, "spring_locked", False, ProfileError),
            up=_speeds(raw["up"], "up"),
            down=_speeds(raw["down"], "down"),
            settle=settle,
            stuck_threshold=number(raw, "stuck_threshold", 0.05, ProfileError, positive=True),
            repeats=integer(raw, "repeats", 1, ProfileError, lo=1),
            command_surfaces=boolean(raw, "command_surfaces", True, ProfileError),
        )
    except ProfileError as err:
        raise ProfileError(f"{p}: {err}") from err
    except (KeyError, TypeError, ValueError) as err:
        raise ProfileError(f"{p}: {type(err).__name__}: {err}") from err
    try:
        _check_total(prof)
    except ProfileError as err:
        raise ProfileError(f"{p}: {err}") from err
    if not abs(prof.eta_te) <= math.radians(45.0):
        raise ProfileError(
            f"{p}: eta_te = {math.degrees(prof.eta_te):g} deg must lie within +-45 deg "
            "(a bare number is in rad)"
        )
    return prof
