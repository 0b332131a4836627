"""The steady model with the stick rule as a function of the rig parameters, fast enough to be
evaluated hundreds of times in a fit.

The bound circulation per unit input, g = K^{-1} T (Eq. 10 with the wake steady), is computed
once with unit effectiveness; an effectiveness factor scales its surface's column of T and so of
g, and the elastic axis enters the torsion moment linearly (D(x_e) = D(0) + x_e (D(1) - D(0)),
Eqs. 12-13), so H = [D; C] g of rollwing_ros.aeroelastic.steady is rebuilt in microseconds.

Along a path of airspeeds (a sweep: up from rest, then down) the stick rule decides the regime
at each speed from the one before, as the twin's friction does (rollwing_ros.rig.rig.DryFriction,
both wings): at rest the wing breaks free when the rolling moment at rest of both wings, 2 q m
(Eq. 24), exceeds the breakaway moment; rolling in direction s it goes on while s 2 q m exceeds
the sliding moment, otherwise it stops (and breaks free the other way at once if |2 q m| exceeds
the breakaway moment). Each change of regime is an event, placed by linear interpolation between
path speeds, so event speeds move continuously with the parameters. Inertia is left out: this is
the quasi-static model (the sweeps dwell at each point until the wing is steady).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rollwing_ros.aero import loads
from rollwing_ros.aero.uvlm import VortexLattice
from rollwing_ros.aeroelastic.config import RigConfig
from rollwing_ros.aeroelastic.steady import rest_state, rolling_state
from rollwing_ros.calibration.parameters import (
    BREAKAWAY,
    ELASTIC_AXIS,
    LE,
    SLIDING,
    STIFFNESS,
    TE,
    starting_values,
)
from rollwing_ros.rig.rig import DryFriction
from rollwing_ros.rig.twin_config import TwinConfig

FloatArray = NDArray[np.floating[Any]]

START, STOP = "start", "stop"


@dataclass(frozen=True)
class Event:
    """A change of regime along a path: ``kind`` start or stop, at ``airspeed`` (m/s), at
    fractional path position ``position`` (index units)."""

    kind: str
    airspeed: float
    position: float


@dataclass(frozen=True)
class Path:
    """Airspeeds in the order the tunnel went through them, with the surfaces (rad) and the
    spring (locked or not) at each."""

    airspeed: FloatArray
    eta_te: FloatArray
    eta_le: FloatArray
    locked: NDArray[np.bool_]

    @classmethod
    def through(
        cls,
        speeds: list[float],
        eta_te: list[float],
        eta_le: list[float],
        locked: list[bool],
        step: float = 0.05,
        start: float = 0.5,
    ) -> tuple[Path, list[int]]:
        """A path from ``start`` m/s through each speed in turn in steps of at most ``step``;
        each segment takes the surfaces and spring of the point it leads to. Returns the path
        and the index of each point on it."""
        u, te, le, lk, idx = [start], [eta_te[0]], [eta_le[0]], [locked[0]], []
        for s, a, b, c in zip(speeds, eta_te, eta_le, locked, strict=True):
            n = max(1, math.ceil(abs(s - u[-1]) / step))
            seg = np.linspace(u[-1], s, n + 1)[1:]
            u.extend(seg.tolist())
            te.extend([a] * n)
            le.extend([b] * n)
            lk.extend([c] * n)
            idx.append(len(u) - 1)
        return cls(np.array(u), np.array(te), np.array(le), np.array(lk, bool)), idx

    @classmethod
    def sweep(
        cls, top: float, low: float, eta_te: float, eta_le: float, locked: bool, step: float = 0.05
    ) -> Path:
        """Up from 0.5 m/s to ``top``, then down to ``low``, fixed surfaces."""
        up = np.arange(0.5, top + 1e-9, step)
        down = np.arange(top - step, low - 1e-9, -step)
        u = np.concatenate([up, down])
        return cls(u, np.full(u.size, eta_te), np.full(u.size, eta_le), np.full(u.size, locked))


class StickModel:
    """The steady model of one rig geometry (lattice, chord, density), parameters by name."""

    def __init__(self, cfg: RigConfig):
        self.cfg = cfg
        te = None if cfg.te is None else replace(cfg.te, effectiveness=1.0)
        le = None if cfg.le is None else replace(cfg.le, effectiveness=1.0)
        lat = cfg.with_(te=te, le=le).build_lattice()
        aero = VortexLattice.assemble(lat)
        g = aero.steady(aero.transfer)
        d0 = np.add(*loads.moment_vectors(lat, 0.0))
        d1 = np.add(*loads.moment_vectors(lat, 1.0))
        c = np.add(*loads.roll_vectors(lat))
        self._h_d0, self._h_d1, self._h_c = d0 @ g, d1 @ g, c @ g
        self.span_over_chord = lat.span

    def H(self, theta: dict[str, float]) -> FloatArray:
        """H of rollwing_ros.aeroelastic.steady at these parameters."""
        xe = theta[ELASTIC_AXIS]
        h = np.vstack([self._h_d0 + xe * (self._h_d1 - self._h_d0), self._h_c])
        h[:, 2] *= theta[TE]
        h[:, 3] *= theta[LE]
        return h

    def _q(self, u: FloatArray) -> FloatArray:
        return self.cfg.air_density * u**2 * self.cfg.chord**3

    def _rest(
        self,
        theta: dict[str, float],
        u: FloatArray,
        eta_te: FloatArray,
        eta_le: FloatArray,
        locked: NDArray[np.bool_],
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        h = self.H(theta)
        q = self._q(u)
        kbar = theta[STIFFNESS] / q
        b = np.vstack([h[0, 2] * eta_te + h[0, 3] * eta_le, h[1, 2] * eta_te + h[1, 3] * eta_le])
        with np.errstate(divide="ignore", invalid="ignore"):
            _, m_free, k_free = rest_state(h, kbar, b, spring_locked=False)
        m_locked = b[1]
        m = np.where(locked, m_locked, m_free)
        k_eff = np.where(locked, np.inf, k_free)
        return h, b, m, k_eff

    def rest_moment(
        self,
        theta: dict[str, float],
        u: FloatArray,
        eta_te: FloatArray,
        eta_le: FloatArray,
        locked: NDArray[np.bool_],
    ) -> FloatArray:
        """Rolling moment at rest of both wings, N m (paper sign; Eq. 24 times 2 rho U^2 c^3);
        NaN beyond the held wing's divergence."""
        _, _, m, k_eff = self._rest(theta, u, eta_te, eta_le, locked)
        out: FloatArray = 2.0 * m * self._q(u)
        return np.where(k_eff > 0.0, out, np.nan)

    def rolling_rate(
        self,
        theta: dict[str, float],
        u: FloatArray,
        eta_te: FloatArray,
        eta_le: FloatArray,
        locked: NDArray[np.bool_],
        direction: FloatArray,
    ) -> FloatArray:
        """Steady roll rate p, rad/s (paper sign), of the wing rolling in ``direction`` (+-1)
        against the sliding friction (Eq. 15); NaN beyond divergence."""
        h, b, _, k_eff = self._rest(theta, u, eta_te, eta_le, locked)
        m_fric = direction * theta[SLIDING] / (2.0 * self._q(u))
        with np.errstate(divide="ignore", invalid="ignore"):
            _, p_free, stiff = rolling_state(h, k_eff, b, m_fric, spring_locked=False)
            _, p_locked, _ = rolling_state(h, k_eff, b, m_fric, spring_locked=True)
        p_bar = np.where(locked, p_locked, np.where(stiff > 0.0, p_free, np.nan))
        out: FloatArray = p_bar * u / self.cfg.chord
        return out

    def scan(
        self, theta: dict[str, float], path: Path, rolling: int = 0
    ) -> tuple[list[int], list[Event]]:
        """The stick rule along ``path`` from the regime ``rolling`` (0 at rest, +-1 rolling):
        the direction of roll at each path speed (0 stuck) and the events."""
        m = self.rest_moment(theta, path.airspeed, path.eta_te, path.eta_le, path.locked)
        m_list = np.nan_to_num(m, nan=0.0).tolist()
        u = path.airspeed.tolist()
        mb, ms = theta[BREAKAWAY], theta[SLIDING]
        d = rolling
        dirs: list[int] = []
        events: list[Event] = []

        def cross(i: int, f0: float, f1: float, kind: str) -> None:
            frac = 0.0 if i == 0 or f0 == f1 else min(max(f0 / (f0 - f1), 0.0), 1.0)
            u0 = u[i - 1] if i > 0 else u[0]
            events.append(Event(kind, u0 + (u[i] - u0) * frac, i - 1 + frac))

        prev = m_list[0]
        for i, mi in enumerate(m_list):
            if d != 0 and d * mi <= ms:
                cross(i, d * prev - ms, d * mi - ms, STOP)
                d = 0
                if abs(mi) > mb:  # breaks free the other way at once
                    d = 1 if mi > 0.0 else -1
                    events.append(Event(START, events[-1].airspeed, events[-1].position))
            elif d == 0 and abs(mi) > mb:
                cross(i, abs(prev) - mb, abs(mi) - mb, START)
                d = 1 if mi > 0.0 else -1
            dirs.append(d)
            prev = mi
        return dirs, events


def roll_rate_along(model: StickModel, theta: dict[str, float], path: Path) -> FloatArray:
    """The steady roll rate (rad/s, paper sign) at each speed of ``path`` under the stick rule:
    0 where the wing is stuck, the rolling solution in its direction elsewhere."""
    dirs, _ = model.scan(theta, path)
    d = np.asarray(dirs, float)
    p = model.rolling_rate(theta, path.airspeed, path.eta_te, path.eta_le, path.locked, d)
    out: FloatArray = np.where(d == 0.0, 0.0, p)
    return out


def starting_point(model: StickModel, cfg: RigConfig, twin: TwinConfig) -> dict[str, float]:
    """Every identifiable parameter's value, the friction as the twin resolves it
    (rollwing_ros.rig.rig.calibrated_friction: both wings at rest at the start and stop speeds,
    unless given), evaluated with the stick model of the same geometry."""
    theta = starting_values(cfg, DryFriction(0.0, 0.0))
    spec = twin.friction
    lk = np.array([cfg.spring_locked])

    def at_rest(u: float) -> float:
        eta_le = spec.calibration_gearing * cfg.eta_te
        m = model.rest_moment(theta, np.array([u]), np.array([cfg.eta_te]), np.array([eta_le]), lk)
        return abs(float(m[0]))

    breakaway = (
        spec.breakaway_moment if spec.breakaway_moment is not None else at_rest(spec.start_speed)
    )
    sliding = spec.sliding_moment if spec.sliding_moment is not None else at_rest(spec.stop_speed)
    theta[BREAKAWAY], theta[SLIDING] = breakaway, min(sliding, breakaway)
    return theta
