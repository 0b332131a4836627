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

The candidate forms of rollwing_ros.calibration.forms, each off at its default: friction
moments times (1 + kappa q) (``friction.load_factor``, as the twin's rollwing_ros.rig.loop);
the Stribeck law (``friction.stribeck_speed``, ``friction.viscous``: the steady roll and the
moment below which no steady roll is left, ``stop_moment``); the lift of incidence times
``lattice.lift_slope_factor`` (as rollwing_ros.aero.uvlm.transfer_matrix); and the tunnel
changing its speed at ``tunnel.ramp_rate`` with the wing's roll inertia (``_scan_dynamic``:
the one form that is not quasi-static).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray
from scipy.special import lambertw

from rollwing_ros.aero import loads
from rollwing_ros.aero.uvlm import VortexLattice
from rollwing_ros.aeroelastic.config import RigConfig
from rollwing_ros.aeroelastic.steady import rest_state, rolling_state
from rollwing_ros.calibration.parameters import (
    BREAKAWAY,
    ELASTIC_AXIS,
    LE,
    LIFT_SLOPE,
    LOAD_FACTOR,
    RAMP_RATE,
    SLIDING,
    STIFFNESS,
    STRIBECK,
    TE,
    VISCOUS,
    starting_values,
)
from rollwing_ros.rig.inertia import InertiaModel
from rollwing_ros.rig.rig import DryFriction
from rollwing_ros.rig.twin_config import TwinConfig, twin_from_dict

#: Bisections of the Stribeck law's steady roll rate (each halves the bracket: 2^-40 of it).
STRIBECK_BISECTIONS = 40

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


def _stribeck_minimum(
    slope: FloatArray, drop: FloatArray, ps: float
) -> tuple[FloatArray, FloatArray]:
    """Where g(x) = slope x + drop exp(-(x/p_S)^2) (x >= 0) has its local minimum beyond its
    local maximum, and g there; (0, drop) where g only rises (g'(x) = 0 needs slope p_S/drop =
    2 y exp(-y^2) = k, y = x/p_S, whose largest value is sqrt(2/e) at y = 1/sqrt 2).

    The root beyond 1/sqrt 2 in closed form: 2 y exp(-y^2) = k is -2y^2 exp(-2y^2) = -k^2/2, so
    -2y^2 = W_{-1}(-k^2/2), Lambert's W on its lower branch (the one below -1, y > 1/sqrt 2);
    -k^2/2 lies in (-1/e, 0) exactly where a local minimum exists. (It was 40 bisections: the
    same root to 1e-12, 30 times slower.)"""
    zero = np.zeros_like(slope)
    if ps <= 0.0:
        return zero, zero
    with np.errstate(invalid="ignore", divide="ignore"):
        k = slope * ps / drop
    interior = np.isfinite(k) & (k > 0.0) & (k < math.sqrt(2.0 / math.e))
    z = np.where(interior, -0.5 * k * k, -0.5 / math.e)
    y = np.sqrt(np.maximum(-0.5 * lambertw(z, -1).real, 0.5))
    x = np.where(interior, ps * y, 0.0)
    g = np.where(interior, slope * x + drop * np.exp(-(y**2)), drop)
    return x, np.minimum(g, drop)


def roll_inertia(cfg: RigConfig) -> float:
    """The twin's roll inertia of this configuration (rollwing_ros.rig.rig.Rig.inertia)."""
    twin = twin_from_dict(cfg.extra.get("twin"))
    return (
        twin.roll_inertia
        or InertiaModel(
            cfg.chord, cfg.span, cfg.fuselage_radius, front_body_length=twin.front_body_length
        ).roll_inertia()
    )


class StickModel:
    """The steady model of one rig geometry (lattice, chord, density), parameters by name."""

    def __init__(self, cfg: RigConfig, inertia: float | None = None):
        self.cfg = cfg
        #: Roll moment of inertia, kg m^2 (only the ramp-rate form uses it): the twin's.
        self.inertia = inertia if inertia is not None else roll_inertia(cfg)
        te = None if cfg.te is None else replace(cfg.te, effectiveness=1.0)
        le = None if cfg.le is None else replace(cfg.le, effectiveness=1.0)
        lat = cfg.with_(
            te=te, le=le, lattice=replace(cfg.lattice, lift_slope_factor=1.0)
        ).build_lattice()
        aero = VortexLattice.assemble(lat)
        g = aero.steady(aero.transfer)
        d0 = np.add(*loads.moment_vectors(lat, 0.0))
        d1 = np.add(*loads.moment_vectors(lat, 1.0))
        c = np.add(*loads.roll_vectors(lat))
        self._h_d0, self._h_d1, self._h_c = d0 @ g, d1 @ g, c @ g
        self.span_over_chord = lat.span

    def H(self, theta: dict[str, float]) -> FloatArray:
        """H of rollwing_ros.aeroelastic.steady at these parameters (the incidence columns,
        twist's and roll rate's, times ``lattice.lift_slope_factor``: the lattice's own
        rollwing_ros.aero.uvlm.transfer_matrix does the same)."""
        xe = theta[ELASTIC_AXIS]
        h = np.vstack([self._h_d0 + xe * (self._h_d1 - self._h_d0), self._h_c])
        h[:, :2] *= theta.get(LIFT_SLOPE, 1.0)
        h[:, 2] *= theta[TE]
        h[:, 3] *= theta[LE]
        return h

    def friction(self, theta: dict[str, float], u: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Breakaway and sliding moments (N m, both wings) at the airspeeds ``u``: the Coulomb
        moments times (1 + kappa q), q = rho U^2 / 2, kappa = ``friction.load_factor`` (0 unless
        given: the load-dependent candidate of calibration.forms)."""
        load = 1.0 + theta.get(LOAD_FACTOR, 0.0) * 0.5 * self.cfg.air_density * u**2
        return theta[BREAKAWAY] * load, theta[SLIDING] * load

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
        m_fric = direction * self.friction(theta, u)[1] / (2.0 * self._q(u))
        with np.errstate(divide="ignore", invalid="ignore"):
            _, p_free, stiff = rolling_state(h, k_eff, b, m_fric, spring_locked=False)
            _, p_locked, _ = rolling_state(h, k_eff, b, m_fric, spring_locked=True)
        p_bar = np.where(locked, p_locked, np.where(stiff > 0.0, p_free, np.nan))
        out: FloatArray = p_bar * u / self.cfg.chord
        if theta.get(STRIBECK, 0.0) > 0.0 or theta.get(VISCOUS, 0.0) > 0.0:
            out = self._stribeck_rate(theta, u, eta_te, eta_le, locked, direction, out)
        return out

    def _stribeck_rate(
        self,
        theta: dict[str, float],
        u: FloatArray,
        eta_te: FloatArray,
        eta_le: FloatArray,
        locked: NDArray[np.bool_],
        direction: FloatArray,
        coulomb: FloatArray,
    ) -> FloatArray:
        """The steady roll rate under the Stribeck law of rollwing_ros.rig.loop (rolling at
        rate p the friction is M_s + (M_b - M_s) exp(-(p/p_S)^2) + c_v |p|): the rolling moment
        is linear in p (roll damping C, Eq. 15), so with a = |p| of the Coulomb solution (the
        sliding moment alone) the rate x solves f(x) = (C + c_v) x + (M_b - M_s) exp(-(x/p_S)^2)
        - C a = 0; the largest root (the branch a wing slowing from a faster roll is on), found
        by bisection beyond f's local minimum (``_stribeck_minimum``); NaN where f stays above 0
        there (no steady roll: it stops)."""
        c = self.roll_damping(theta, u, eta_te, eta_le, locked)
        cv = theta.get(VISCOUS, 0.0)
        ps = theta.get(STRIBECK, 0.0)
        mb, ms = self.friction(theta, u)
        dm = mb - ms
        a = np.abs(coulomb)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            ce = c + cv
            rhs = c * a

            def f(x: FloatArray) -> FloatArray:
                e = np.exp(-((x / ps) ** 2)) if ps > 0.0 else np.zeros_like(x)
                out: FloatArray = ce * x + dm * e - rhs
                return out

            x_min, _ = _stribeck_minimum(ce, dm, ps)
            lo = x_min.copy()
            hi = np.maximum(rhs / ce, lo)
            ok = (f(lo) <= 0.0) & np.isfinite(coulomb) & (np.sign(coulomb) == direction)
            for _ in range(STRIBECK_BISECTIONS):
                mid = 0.5 * (lo + hi)
                below = f(mid) <= 0.0
                lo = np.where(below, mid, lo)
                hi = np.where(below, hi, mid)
        out: FloatArray = np.where(ok, direction * 0.5 * (lo + hi), np.nan)
        return out

    def stop_moment(self, theta: dict[str, float], path: Path) -> FloatArray:
        """Rolling, the wing stops where |moment at rest| falls below this (N m): the sliding
        moment under the dry law; under the Stribeck law the least friction plus damping moment
        over the rates it can roll at, min over p > 0 of (C + c_v) p + M_s + (M_b - M_s)
        exp(-(p/p_S)^2) (below it no steady roll exists)."""
        mb, ms = self.friction(theta, path.airspeed)
        ps = theta.get(STRIBECK, 0.0)
        if ps <= 0.0:
            return ms
        c = self.roll_damping(theta, path.airspeed, path.eta_te, path.eta_le, path.locked)
        c = np.nan_to_num(c, nan=0.0) + theta.get(VISCOUS, 0.0)
        _, g_min = _stribeck_minimum(c, mb - ms, ps)
        out: FloatArray = ms + g_min
        return out

    def scan(
        self, theta: dict[str, float], path: Path, rolling: int = 0
    ) -> tuple[list[int], list[Event]]:
        """The stick rule along ``path`` from the regime ``rolling`` (0 at rest, +-1 rolling):
        the direction of roll at each path speed (0 stuck) and the events."""
        if theta.get(RAMP_RATE, 0.0) > 0.0:
            return self._scan_dynamic(theta, path, rolling)
        m = np.nan_to_num(
            self.rest_moment(theta, path.airspeed, path.eta_te, path.eta_le, path.locked), nan=0.0
        )
        u = path.airspeed
        mb, _ = self.friction(theta, u)
        ms = self.stop_moment(theta, path)
        n = u.size
        dirs = np.zeros(n, int)
        events: list[Event] = []

        def cross(i: int, f0: float, f1: float, kind: str) -> None:
            f0, f1 = float(f0), float(f1)
            frac = 0.0 if i == 0 or f0 == f1 else min(max(f0 / (f0 - f1), 0.0), 1.0)
            u0 = float(u[i - 1] if i > 0 else u[0])
            events.append(Event(kind, u0 + (float(u[i]) - u0) * frac, i - 1 + frac))

        # From one change of regime to the next by a vectorised search: at rest the first speed
        # where |m| exceeds the breakaway moment, rolling the first where d m falls to the
        # sliding moment (where it also exceeds the breakaway it breaks free the other way).
        i, d = 0, rolling
        while i < n:
            hit = np.abs(m[i:]) > mb[i:] if d == 0 else d * m[i:] <= ms[i:]
            k = int(np.argmax(hit))
            if not hit[k]:
                dirs[i:] = d
                break
            j = i + k
            h = j - 1 if j else 0
            dirs[i:j] = d
            if d == 0:
                cross(j, abs(m[h]) - mb[h], abs(m[j]) - mb[j], START)
                d = 1 if m[j] > 0.0 else -1
            else:
                cross(j, d * m[h] - ms[h], d * m[j] - ms[j], STOP)
                d = 0
                if abs(m[j]) > mb[j]:  # breaks free the other way at once
                    d = 1 if m[j] > 0.0 else -1
                    events.append(Event(START, events[-1].airspeed, events[-1].position))
            dirs[j] = d
            i = j + 1
        return dirs.tolist(), events

    def roll_damping(
        self,
        theta: dict[str, float],
        u: FloatArray,
        eta_te: FloatArray,
        eta_le: FloatArray,
        locked: NDArray[np.bool_],
    ) -> FloatArray:
        """Aerodynamic roll damping of both wings, N m s/rad: minus the rolling moment's
        derivative in p with the twist following (Eqs. 13, 15: the steady roll rate is linear in
        the friction moment, dp/dM = 1/(-C)); NaN beyond divergence."""
        h, _, _, k_eff = self._rest(theta, u, eta_te, eta_le, locked)
        with np.errstate(divide="ignore", invalid="ignore"):
            det = k_eff * h[1, 1] - h[0, 1] * h[1, 0]
            slope = np.where(locked, 1.0 / h[1, 1], k_eff / det)
            dp_dm = slope * u / self.cfg.chord / (2.0 * self._q(u))
            out: FloatArray = np.where(dp_dm < 0.0, -1.0 / dp_dm, np.nan)
        return out

    def _scan_dynamic(
        self, theta: dict[str, float], path: Path, rolling: int
    ) -> tuple[list[int], list[Event]]:
        """The stick rule with the wing's roll inertia I (``inertia``) while the tunnel changes
        its speed at ``tunnel.ramp_rate`` a (m/s^2) between path speeds: the paper's reading of
        stop < start ("an inertial rolling moment when the flow velocity is decreasing and the
        wing is still rolling"). Rolling in direction d, I dp/dt = C (p_s - p) with C the roll
        damping and p_s the steady rate against the sliding friction (Eq. 15), integrated exactly
        over each step of dt = |dU|/a (C and p_s held); the wing stops where p reaches 0 (placed
        within the step) and the stick rule decides there; from rest it breaks free as in
        ``scan``."""
        a = theta[RAMP_RATE]
        u_a = path.airspeed
        te, le, lk = path.eta_te, path.eta_le, path.locked
        m = np.nan_to_num(self.rest_moment(theta, u_a, te, le, lk), nan=0.0)
        mb, _ = self.friction(theta, u_a)
        ones = np.ones_like(u_a)
        p_plus = np.nan_to_num(self.rolling_rate(theta, u_a, te, le, lk, ones), nan=0.0)
        p_minus = np.nan_to_num(self.rolling_rate(theta, u_a, te, le, lk, -ones), nan=0.0)
        damping = self.roll_damping(theta, u_a, te, le, lk)
        tau = np.nan_to_num(self.inertia / damping, nan=0.0, posinf=0.0)
        dirs, kinds, speeds, positions = _dynamic_kernel(
            u_a, m, mb, p_plus, p_minus, tau, float(a), int(rolling)
        )
        events = [
            Event(START if k == 1 else STOP, float(v), float(x))
            for k, v, x in zip(kinds.tolist(), speeds.tolist(), positions.tolist(), strict=True)
        ]
        return dirs.tolist(), events


@njit(cache=True)
def _dynamic_kernel(u, m, mb, p_plus, p_minus, tau, a, rolling):  # type: ignore[no-untyped-def]
    """StickModel._scan_dynamic's loop, compiled: the direction at each path speed, and the
    events (kind 1 start, 2 stop; speed; path position)."""
    n = u.size
    dirs = np.zeros(n, np.int64)
    kinds = np.zeros(2 * n + 2, np.int64)
    speeds = np.zeros(2 * n + 2)
    positions = np.zeros(2 * n + 2)
    n_ev = 0
    d = rolling
    p = 0.0
    if d > 0:
        p = p_plus[0]
    elif d < 0:
        p = p_minus[0]
    for i in range(n):
        mi = m[i]
        du = abs(u[i] - u[i - 1]) if i > 0 else 0.0
        dt = du / a
        u0 = u[i - 1] if i > 0 else u[0]
        if d != 0:
            target = p_plus[i] if d > 0 else p_minus[i]
            decay = np.exp(-dt / tau[i]) if tau[i] > 0.0 else 0.0
            p_new = target + (p - target) * decay
            if d * p_new <= 0.0:
                frac = 1.0
                ratio = (p - target) / -target if d * target < 0.0 else 0.0
                if ratio >= 1.0 and tau[i] > 0.0 and dt > 0.0:
                    frac = min(tau[i] * np.log(ratio) / dt, 1.0)
                kinds[n_ev] = 2
                speeds[n_ev] = u0 + (u[i] - u0) * frac
                positions[n_ev] = i - 1 + frac
                n_ev += 1
                d = 0
                p = 0.0
                if abs(mi) > mb[i]:
                    d = 1 if mi > 0.0 else -1
                    kinds[n_ev] = 1
                    speeds[n_ev] = speeds[n_ev - 1]
                    positions[n_ev] = positions[n_ev - 1]
                    n_ev += 1
            else:
                p = p_new
        elif abs(mi) > mb[i]:
            prev = m[i - 1] if i > 0 else mi
            f0 = abs(prev) - (mb[i - 1] if i > 0 else mb[i])
            f1 = abs(mi) - mb[i]
            frac = 0.0
            if i > 0 and f0 != f1:
                frac = min(max(f0 / (f0 - f1), 0.0), 1.0)
            kinds[n_ev] = 1
            speeds[n_ev] = u0 + (u[i] - u0) * frac
            positions[n_ev] = i - 1 + frac
            n_ev += 1
            d = 1 if mi > 0.0 else -1
            target = p_plus[i] if d > 0 else p_minus[i]
            decay = np.exp(-dt * (1.0 - frac) / tau[i]) if tau[i] > 0.0 else 0.0
            p = d * max(d * target * (1.0 - decay), 0.0)
        dirs[i] = d
    return dirs, kinds[:n_ev], speeds[:n_ev], positions[:n_ev]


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


def warm() -> None:
    """Compile (or load from numba's cache) the dynamic scan's kernel: run by scripts/setup.sh
    so that the first calibration of a ramp form does not compile it."""
    z = np.zeros(2)
    _dynamic_kernel(np.array([1.0, 2.0]), z, z + 1.0, z, z, z + 1.0, 1.0, 0)


if __name__ == "__main__":
    warm()
