"""Bounded least squares of the stick model (stick_model) on measured runs (measurements,
speeds), with confidence intervals, correlations, and the parameters the data cannot separate.

Residuals, each divided by its standard deviation (measurements): the roll rate of every
rolling steady point against the model's steady rolling rate in the same direction (Eq. 15 with
the sliding friction; the rolling solution is used whatever the stick rule says there, so the
residual is smooth in the parameters); and every measured start and stop against the model's
event of the same kind nearest on the same path (the stick rule along the path). A measured event
the model does not have at all counts MISSING standard deviations. A sliding friction above the
breakaway friction is penalised. The points of a sign group (measurements: after a stop close
to the R30A's peak, where the sign is not measured) are compared with the sign, common to the
group, that fits them best: each group's measured rates and directions are taken as they are and
mirrored, and the smaller sum of squares kept (Objective.signs says which).

Separability. Before the fit, a parameter on which no residual depends is held at its starting
value (for instance the leading-edge effectiveness when no point has a leading-edge rotation).
After it, when J^T J of the scaled Jacobian is numerically singular (smallest to largest
eigenvalue below SINGULAR), the data determine only a combination of the parameters in its null
direction: one of them (parameters.HOLD_ORDER) is held at its starting value and the fit repeats.
Either way calibrate says so and names them.

Confidence. Covariance (J^T J)^-1 scaled by max(1, reduced chi-square), so that intervals are
never narrower than the stated uncertainties allow nor than the scatter shows; 95 % intervals
with Student's t on the residual degrees of freedom.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import optimize
from scipy.special import stdtrit

from rollwing_ros.calibration.measurements import Run
from rollwing_ros.calibration.parameters import BREAKAWAY, HOLD_ORDER, PARAMETERS, SLIDING
from rollwing_ros.calibration.stick_model import Event, StickModel

FloatArray = NDArray[np.floating[Any]]

MISSING = 10.0
DIVERGED = 50.0
SINGULAR = 1e-9
INSENSITIVE = 1e-7


@dataclass
class FitResult:
    """What calibrate found (parameter names as rollwing_ros.ros.nodes.rig_params has them)."""

    start: dict[str, float]
    values: dict[str, float]
    fitted: list[str]
    held: dict[str, str] = field(default_factory=dict)
    #: Held because no residual depends on them (the posterior draws them from their prior).
    insensitive: list[str] = field(default_factory=list)
    ci95: dict[str, float] = field(default_factory=dict)
    correlation: list[list[float]] = field(default_factory=list)
    at_bound: list[str] = field(default_factory=list)
    chi2_reduced: float = 0.0
    dof: int = 0
    residuals: int = 0
    nfev: int = 0
    message: str = ""


def match_event(
    model_events: list[Event], kind: str, position: float, used: set[int]
) -> Event | None:
    best, best_d = None, math.inf
    for i, e in enumerate(model_events):
        if e.kind != kind or i in used:
            continue
        d = abs(e.position - position)
        if d < best_d:
            best, best_d = i, d
    if best is None:
        return None
    used.add(best)
    return model_events[best]


def matched_events(model: StickModel, run: Run, theta: dict[str, float]) -> list[Event | None]:
    """The model's event matched to each measured event of ``run`` at ``theta``: of the same
    kind, nearest along the path, each used once (None: none left). What the fit, the event
    table (calibration.output) and the prediction (calibration.crossval) compare."""
    _, events = model.scan(theta, run.path)
    used: set[int] = set()
    return [match_event(events, e.kind, e.position, used) for e in run.events]


class Objective:
    """The residual vector of a set of runs as a function of the parameter values."""

    def __init__(self, model: StickModel, runs: list[Run]):
        self.model = model
        self.runs = runs
        self._rolling = []
        for r in runs:
            pts = [p for p in r.points if p.direction != 0]
            self._rolling.append(
                (
                    np.array([p.airspeed for p in pts]),
                    np.array([p.eta_te for p in pts]),
                    np.array([p.eta_le for p in pts]),
                    np.array([p.locked for p in pts], bool),
                    np.array([float(p.direction) for p in pts]),
                    np.array([p.roll_rate for p in pts]),
                    np.array([p.sigma for p in pts]),
                    np.array([p.sign_group for p in pts], int),
                )
            )

    @property
    def size(self) -> int:
        return (
            sum(
                len(r[0]) + len(run.events) for r, run in zip(self._rolling, self.runs, strict=True)
            )
            + 1
        )

    def _rate_residuals(
        self, theta: dict[str, float], arrays: tuple[Any, ...]
    ) -> tuple[FloatArray, dict[int, int]]:
        """One run's rolling points' model-minus-measured roll rates, rad/s (not finite where the
        model diverges), and the sign taken for each sign group (+1: as measured, -1: mirrored)."""
        u, te, le, lk, d, p, s, g = arrays
        diff = self.model.rolling_rate(theta, u, te, le, lk, d) - p
        signs = {}
        for k in np.unique(g[g > 0]).tolist():
            sel = g == k
            mirrored = self.model.rolling_rate(theta, u[sel], te[sel], le[sel], lk[sel], -d[sel])
            mirrored = mirrored + p[sel]
            signs[k] = -1 if _sumsq(mirrored / s[sel]) < _sumsq(diff[sel] / s[sel]) else 1
            if signs[k] < 0:
                diff[sel] = mirrored
        return diff, signs

    @property
    def n_rates(self) -> int:
        """Rolling points over every run."""
        return sum(a[0].size for a in self._rolling)

    def rate_residuals(self, theta: dict[str, float]) -> list[tuple[FloatArray, FloatArray]]:
        """Per run, its rolling points' model-minus-measured roll rates, rad/s (not finite where
        the model diverges), and their stated sds (both empty: no rolling point)."""
        return [
            (self._rate_residuals(theta, a)[0], a[6]) if a[0].size else (a[0], a[6])
            for a in self._rolling
        ]

    def signs(self, theta: dict[str, float]) -> list[dict[int, int]]:
        """Per run, the sign each sign group is given at ``theta`` (+1 as measured)."""
        return [self._rate_residuals(theta, a)[1] if a[0].size else {} for a in self._rolling]

    def __call__(self, theta: dict[str, float]) -> FloatArray:
        out: list[float] = []
        for run, arrays in zip(self.runs, self._rolling, strict=True):
            if arrays[0].size:
                r = self._rate_residuals(theta, arrays)[0] / arrays[6]
                out.extend(np.where(np.isfinite(r), r, DIVERGED).tolist())
            if run.events:
                for e, m in zip(run.events, matched_events(self.model, run, theta), strict=True):
                    out.append(MISSING if m is None else (m.airspeed - e.speed) / e.sigma)
        mb, ms = theta[BREAKAWAY], theta[SLIDING]
        out.append(max(0.0, ms - mb) / (0.01 * max(mb, 1e-12)))
        return np.asarray(out)

    def rate_rms(self, theta: dict[str, float]) -> float:
        """RMS of the rolling points' roll-rate residuals, rad/s (NaN: no rolling point)."""
        res = []
        for arrays in self._rolling:
            if arrays[0].size:
                res.extend(self._rate_residuals(theta, arrays)[0].tolist())
        a = np.asarray(res)
        return float(np.sqrt(np.mean(a**2))) if a.size and np.all(np.isfinite(a)) else math.nan


def _sumsq(r: FloatArray) -> float:
    """Sum of squares, a diverged residual counting DIVERGED."""
    r = np.where(np.isfinite(r), r, DIVERGED)
    return float(r @ r)


class _Scaled:
    """Parameters as O(1) numbers: relative ones divided by their start value."""

    def __init__(
        self,
        start: dict[str, float],
        names: list[str],
        ties: dict[str, str] | None = None,
        bounds: dict[str, tuple[float, float]] | None = None,
    ):
        self.start, self.names = start, names
        self.ties = ties or {}
        limits = {n: (PARAMETERS[n].lo, PARAMETERS[n].hi) for n in names}
        limits.update({n: b for n, b in (bounds or {}).items() if n in limits})
        self.scale = np.array(
            [start[n] if PARAMETERS[n].relative else PARAMETERS[n].typical for n in names], float
        )
        abs_scale = np.where([PARAMETERS[n].relative for n in names], 1.0, self.scale)
        self.lo = np.array([limits[n][0] for n in names]) / abs_scale
        self.hi = np.array([limits[n][1] for n in names]) / abs_scale

    def x0(self) -> FloatArray:
        return np.array([self.start[n] for n in self.names]) / self.scale

    def theta(self, x: FloatArray, base: dict[str, float]) -> dict[str, float]:
        out = dict(base)
        out.update({n: float(v) for n, v in zip(self.names, x * self.scale, strict=True)})
        for tied, source in self.ties.items():
            out[tied] = out[source]
        return out


def _jacobian(fun: Any, x: FloatArray, step: float = 1e-4) -> FloatArray:
    f0 = fun(x)
    cols = []
    for i in range(x.size):
        h = step * max(abs(x[i]), 1e-3)
        xp, xm = x.copy(), x.copy()
        xp[i] += h
        xm[i] -= h
        cols.append((fun(xp) - fun(xm)) / (2 * h))
    return np.column_stack(cols) if cols else np.zeros((f0.size, 0))


def calibrate(
    model: StickModel,
    runs: list[Run],
    start: dict[str, float],
    fit: tuple[str, ...],
    ties: dict[str, str] | None = None,
    bounds: dict[str, tuple[float, float]] | None = None,
) -> FitResult:
    """Fit ``fit`` (names of parameters.PARAMETERS) from ``start``; see the module docstring.
    ``ties`` sets a parameter equal to another (name: the one it follows, which is fitted);
    ``bounds`` replaces parameters' bounds (the model forms of calibration.forms)."""
    objective = Objective(model, runs)
    ties = dict(ties or {})
    start = _Scaled(start, [], ties).theta(np.zeros(0), start)
    names = [n for n in fit if n not in ties]
    held: dict[str, str] = {}
    insensitive: list[str] = []
    values = dict(start)
    # 1. Parameters no residual depends on
    sc = _Scaled(start, names, ties, bounds)
    jac = _jacobian(lambda x: objective(sc.theta(x, start)), sc.x0())
    norms = np.linalg.norm(jac, axis=0)
    top = float(norms.max()) if norms.size else 0.0
    for n, v in zip(list(names), norms, strict=True):
        if top == 0.0 or v <= INSENSITIVE * top:
            held[n] = "the data do not depend on it (nothing measured that it acts on)"
            names.remove(n)
            insensitive.append(n)
    result = FitResult(start=dict(start), values=values, fitted=[])
    while True:
        if not names:
            result.message = "nothing left to fit"
            break
        sc = _Scaled(start, names, ties, bounds)

        def fun(x: FloatArray, sc: _Scaled = sc) -> FloatArray:
            return objective(sc.theta(x, start))

        lo, hi = sc.lo, sc.hi
        x0 = np.clip(sc.x0(), lo + 1e-9, hi - 1e-9)
        sol = optimize.least_squares(
            fun, x0, bounds=(lo, hi), method="trf", diff_step=1e-4, x_scale=1.0
        )
        result.nfev += int(sol.nfev)
        jac = _jacobian(fun, sol.x)
        jtj = jac.T @ jac
        w, v = np.linalg.eigh(jtj)
        if w[-1] <= 0.0 or w[0] / w[-1] < SINGULAR:
            null = v[:, 0]
            members = [n for n, c in zip(names, null, strict=True) if abs(c) > 0.1]
            hold = next((n for n in HOLD_ORDER if n in members), names[-1])
            others = ", ".join(m for m in members if m != hold)
            held[hold] = (
                f"the data determine only a combination of it with {others}"
                if others
                else "the data do not determine it"
            )
            names.remove(hold)
            continue
        values = sc.theta(sol.x, start)
        m, n = jac.shape
        m -= 1  # the last residual is the sliding <= breakaway penalty, zero inside the bounds
        dof = m - n
        chi2 = float(sol.fun @ sol.fun)
        red = chi2 / dof if dof > 0 else 1.0
        cov = np.linalg.inv(jtj) * max(1.0, red)
        tq = float(stdtrit(dof, 0.975)) if dof > 0 else 1.96
        sd = np.sqrt(np.clip(np.diag(cov), 0.0, None))
        result.values = values
        result.fitted = list(names)
        result.ci95 = {nm: float(tq * s * k) for nm, s, k in zip(names, sd, sc.scale, strict=True)}
        corr = cov / np.outer(sd, sd)
        result.correlation = [[round(float(c), 4) for c in row] for row in corr]
        result.at_bound = [
            nm
            for nm, x, a, b in zip(names, sol.x, lo, hi, strict=True)
            if x <= a * (1 + 1e-6) or x >= b * (1 - 1e-6)
        ]
        result.chi2_reduced, result.dof, result.residuals = red, dof, m
        result.message = str(sol.message)
        break
    result.held = held
    result.insensitive = insensitive
    return result
