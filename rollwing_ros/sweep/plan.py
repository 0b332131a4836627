"""A ramp profile checked against the rig it is to run on, before anything moves.

A profile that loads (:mod:`rollwing_ros.sweep.profile`) is well formed; whether it can run depends
on the rig. :func:`check_plan` lists every problem at once (an empty list: runnable) and
:func:`require_runnable` raises :class:`PlanError` with all of them. The checks, and why:

* **Speeds** within [0, top speed] (``twin.tunnel.max_speed``). The tunnel clips its setpoint at
  its top speed, so a point above it is never reached: the sweep waits for it for ever.
* **Deflections** |eta_te| and |eta_le| = |r eta_te| within ``twin.max_deflection`` (only when the
  profile commands the surfaces). The rig refuses a larger command, and the points would not be
  the profile's.
* **Steady window** against the sample rates: the window over which a point is averaged must hold
  at least :data:`MIN_WINDOW_SAMPLES` R30A samples (``twin.r30a.sample_rate``) for a mean and a
  spread worth the name, and at least :data:`MIN_STATE_SAMPLES` tunnel-state samples (the sim
  node's ``state_rate``), the fewest :func:`rollwing_ros.analysis.steady_points.steady_points`
  uses from a bag.
* **Window within max_wait**: measuring starts ``dwell`` s after the tunnel arrives and a point is
  taken as it is ``max_wait`` s after arrival, so ``dwell + window`` must fit in ``max_wait``;
  otherwise every point is taken, unsettled, at its first full window.
* **Points**: (up + down) x repeats at most ``max_points``.

The limits (:class:`RigLimits`) come from the rig configuration (``twin:`` section of the YAML,
:mod:`rollwing_ros.rig.twin_config`), optionally with the sim node's parameter overrides applied
(:func:`rig_limits`); nothing about the rig is assumed here beyond documented defaults.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from rollwing_ros.aeroelastic.config import load_config
from rollwing_ros.rig.twin_config import TwinConfig, twin_from_dict
from rollwing_ros.sweep.profile import MAX_POINTS, RampProfile

#: The rig configuration the sim node runs by default (its ``config`` parameter): a name in
#: rollwing_ros/config.
DEFAULT_CONFIG = "experimental_rig"

#: The sim node's default publish rate of tunnel and wing state, Hz (its ``state_rate``).
DEFAULT_STATE_RATE = 100.0

#: Fewest R30A samples in a steady window: enough for a mean roll rate and its spread (the
#: paper's rig at 1 kHz with a 1 s window has 1000).
MIN_WINDOW_SAMPLES = 20

#: Fewest tunnel-state samples in a steady window: steady_points (rollwing_ros.analysis) drops a
#: plateau with fewer than 4 samples in its window.
MIN_STATE_SAMPLES = 4

#: The sim-node parameters that set a limit (in the node's units: m/s, rad, Hz, Hz) and the
#: RigLimits field each sets.
OVERRIDES = {
    "tunnel.max_speed": "max_speed",
    "max_deflection": "max_deflection",
    "r30a.sample_rate": "r30a_rate",
    "state_rate": "state_rate",
}

#: Slack in comparisons of values that went through unit conversions.
_EPS = 1e-9


class PlanError(ValueError):
    """A ramp profile that cannot run on the rig; the message names the profile and every problem."""


@dataclass(frozen=True)
class RigLimits:
    """What a ramp profile must respect on one rig (SI).

    Attributes:
        max_speed: the tunnel's top speed, m/s.
        max_deflection: the control-surface deflection limit, rad.
        r30a_rate: the R30A channel's sample rate, Hz.
        state_rate: the publish rate of the tunnel state, Hz.
        max_points: most points a run may have.
    """

    max_speed: float
    max_deflection: float
    r30a_rate: float
    state_rate: float = DEFAULT_STATE_RATE
    max_points: int = MAX_POINTS

    def __post_init__(self) -> None:
        for name in ("max_speed", "max_deflection", "r30a_rate", "state_rate"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"rig limit {name} must be positive and finite (got {v})")
        if self.max_points < 1:
            raise ValueError(f"rig limit max_points must be >= 1 (got {self.max_points})")

    @classmethod
    def from_twin(
        cls,
        twin: TwinConfig,
        r30a_rate: float | None = None,
        state_rate: float = DEFAULT_STATE_RATE,
    ) -> RigLimits:
        """The limits of a twin configuration; ``r30a_rate`` None: the configured sample rate."""
        return cls(
            max_speed=float(twin.tunnel.max_speed),
            max_deflection=float(twin.max_deflection),
            r30a_rate=float(twin.r30a.sample_rate if r30a_rate is None else r30a_rate),
            state_rate=float(state_rate),
        )


def rig_limits(
    config_path: str | Path | None = None,
    overrides: Mapping[str, Any] | None = None,
    r30a_rate: float | None = None,
    state_rate: float = DEFAULT_STATE_RATE,
) -> RigLimits:
    """The limits of a rig configuration (default: the sim node's, ``experimental_rig``).

    ``overrides`` are sim-node parameters as given on a command line (``tunnel.max_speed`` m/s,
    ``max_deflection`` rad, ``r30a.sample_rate`` Hz, ``state_rate`` Hz; numbers or strings such as
    "30.0"); they apply on top of the file and of ``r30a_rate``/``state_rate``, as ``-p`` does on
    top of the node's defaults. Other keys are ignored.

    Raises:
        ConfigError: the configuration cannot be loaded.
        PlanError: an override that is not a number or not a valid limit.
    """
    cfg = load_config(DEFAULT_CONFIG if config_path is None else config_path)
    twin = twin_from_dict(cfg.extra.get("twin"))
    limits = RigLimits.from_twin(twin, r30a_rate=r30a_rate, state_rate=state_rate)
    return _apply_overrides(twin, limits, overrides or {})


def _apply_overrides(
    twin: TwinConfig, limits: RigLimits, overrides: Mapping[str, Any]
) -> RigLimits:
    """The limits with the sim-node overrides applied (each validated as the twin validates it)."""
    changes: dict[str, Any] = {
        field: _override(key, overrides[key], twin)
        for key, field in OVERRIDES.items()
        if key in overrides
    }
    return replace(limits, **changes)


def _override(key: str, value: Any, twin: TwinConfig) -> float:
    """One override as a number, checked by the configuration class that owns the field."""
    try:
        v = float(value)
        if key == "tunnel.max_speed":
            return replace(twin.tunnel, max_speed=v).max_speed
        if key == "max_deflection":
            return replace(twin, max_deflection=v).max_deflection
        if key == "r30a.sample_rate":
            return replace(twin.r30a, sample_rate=v).sample_rate
        return RigLimits(1.0, 1.0, 1.0, state_rate=v).state_rate
    except (TypeError, ValueError) as err:
        raise PlanError(f"override {key}={value!r}: {err}") from err


def check_plan(profile: RampProfile, limits: RigLimits) -> list[str]:
    """Every reason the profile cannot run on a rig with these limits; empty: it can."""
    return [
        *_check_points(profile, limits),
        *_check_speeds("up", profile.up, limits),
        *_check_speeds("down", profile.down, limits),
        *_check_deflections(profile, limits),
        *_check_window(profile, limits),
    ]


def require_runnable(
    profile: RampProfile, limits: RigLimits, source: str | Path | None = None
) -> None:
    """Raise PlanError unless the profile can run; ``source``: the profile's file, for the message.

    Raises:
        PlanError: ``ramp profile <name> (<source>) cannot run on this rig: <problem>; <problem>``.
    """
    problems = check_plan(profile, limits)
    if problems:
        label = profile.name if source is None else f"{profile.name} ({source})"
        raise PlanError(f"ramp profile {label} cannot run on this rig: " + "; ".join(problems))


def _fmt(x: float) -> str:
    """A value for a message: six significant figures, always with a decimal point or exponent."""
    return repr(float(f"{x:.6g}"))


def _check_points(profile: RampProfile, limits: RigLimits) -> list[str]:
    per_pass = len(profile.up) + len(profile.down)
    total = per_pass * profile.repeats
    if total <= limits.max_points:
        return []
    return [
        f"points: (up {len(profile.up)} + down {len(profile.down)}) x repeats "
        f"{profile.repeats} = {total} exceeds the limit of {limits.max_points} points"
    ]


def _check_speeds(branch: str, speeds: Sequence[float], limits: RigLimits) -> list[str]:
    top = limits.max_speed
    bad = [u for u in speeds if not (math.isfinite(u) and 0.0 <= u <= top + _EPS)]
    if not bad:
        return []
    first = bad[0]
    what = (
        f"exceeds the tunnel's top speed {_fmt(top)} m/s (twin.tunnel.max_speed)"
        if first > top
        else f"is outside 0..{_fmt(top)} m/s"
    )
    return [
        f"{branch}: {_fmt(first)} m/s {what}; {len(bad)} of {len(speeds)} {branch} speeds lie "
        f"outside 0..{_fmt(top)} m/s"
    ]


def _check_deflections(profile: RampProfile, limits: RigLimits) -> list[str]:
    if not profile.command_surfaces:
        return []
    limit = f"the rig's deflection limit {_fmt(math.degrees(limits.max_deflection))} deg"
    where = "(twin.max_deflection)"
    out = []
    te, le = math.degrees(profile.eta_te), math.degrees(profile.eta_le)
    if not abs(profile.eta_te) <= limits.max_deflection + _EPS:
        out.append(f"eta_te: {_fmt(te)} deg exceeds {limit} {where}")
    if not abs(profile.eta_le) <= limits.max_deflection + _EPS:
        out.append(
            f"eta_le (gearing_ratio {profile.gearing_ratio:g} x eta_te {te:g} deg): "
            f"{_fmt(le)} deg exceeds {limit} {where}"
        )
    return out


def _samples(window: float, rate: float) -> int:
    """Samples at ``rate`` Hz in a window of ``window`` s."""
    return math.floor(window * rate + _EPS)


def _check_window(profile: RampProfile, limits: RigLimits) -> list[str]:
    rule = profile.settle
    out = []
    for rate, what, source, minimum, why in (
        (
            limits.r30a_rate,
            "the R30A's",
            "twin.r30a.sample_rate",
            MIN_WINDOW_SAMPLES,
            "a steady point needs",
        ),
        (
            limits.state_rate,
            "the tunnel-state rate",
            "state_rate",
            MIN_STATE_SAMPLES,
            "the steady-point analysis needs",
        ),
    ):
        n = _samples(rule.window, rate)
        if n < minimum:
            out.append(
                f"settle.window: {_fmt(rule.window)} s at {what} {_fmt(rate)} Hz ({source}) "
                f"holds {n} samples, fewer than the {minimum} {why}"
            )
    if rule.dwell + rule.window > rule.max_wait + _EPS:
        out.append(
            f"settle.window: dwell {_fmt(rule.dwell)} s + window {_fmt(rule.window)} s = "
            f"{_fmt(rule.dwell + rule.window)} s exceeds settle.max_wait {_fmt(rule.max_wait)} s: "
            "every point would be taken unsettled at its first window"
        )
    return out
