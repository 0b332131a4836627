"""Re-identification while the run goes: the rig's parameters fitted again each time a steady
point has settled, from the measured streams received so far.

What is fitted, and how, is what ``python -m rollwing_ros.calibrate BAG`` does on the finished
bag, from the same start:

* **the start** is calibrate's for a bag with this /rig/description
  (rollwing_ros.ros.jobs.calibrate_job.starting_configuration: the description's rig
  configuration, or ``config``, with a params file on top; the stick model of its geometry; the
  friction resolved as the twin resolves it), never the description's recorded values; a
  description of another rig, or with another value of an unfitted model parameter, is refused
  as calibrate refuses the bag (calibrate_job.check_description);
* **the model form** is calibrate's default on bags (calibration.forms.BAG_FORM) unless told;
* **the measurements** are found by the very function that reads a bag,
  rollwing_ros.calibration.measurements.run_from_columns (plateau_points' steady points, the
  surfaces and spring from /wing/state, the sign groups, the events), applied to the columns
  received so far, cut at the end of the last setpoint plateau that has *settled*: the setpoint
  has changed after it and both the R30A and the wing state have samples up to its end (a
  plateau still going on is left out, as is one whose window has not all arrived);
* **the fit** is calibration.fit.calibrate's bounded least squares with its linearised 95 %
  intervals (``ci95``: Student's t on the residual degrees of freedom, the covariance scaled by
  max(1, reduced chi-square)). The first fit is calibration.crossval.fit_form from the
  configuration's start, exactly as calibrate's; each later one starts from the previous
  estimate (the parameters it fitted; the others from the configuration's start) within the
  same bounds as the configuration's start has (a relative parameter's bounds are factors on
  its start value in calibration.fit, so they are rescaled to stay those of the configuration).
  No posterior (MCMC) live.

Offline, calibrate reports in calibration.json's ``fitted`` the *posterior's* median
(``value``) and central 95 % credible interval (``interval95``, ``ci95`` its half-width), with
the least-squares value beside it (``least_squares``); an estimate here is the least-squares one,
to be held against calibration.crossval.fit_form's ``values`` and ``ci95`` (the same estimator
on the whole run), not against the posterior's interval.

Each stream is appended in stamp order (stamps in s, as the messages' headers give them) into
columns that grow by doubling (amortised O(1) per sample); nothing is re-fitted unless a new
steady point has settled since the last fit.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rollwing_ros.calibration.crossval import fit_form
from rollwing_ros.calibration.fit import FitResult, calibrate
from rollwing_ros.calibration.forms import ModelForm
from rollwing_ros.calibration.measurements import (
    MeasurementError,
    R30AColumns,
    Run,
    TunnelColumns,
    WingColumns,
    run_from_columns,
)
from rollwing_ros.calibration.parameters import PARAMETERS
from rollwing_ros.interfaces.rig_description import RigDescription
from rollwing_ros.ros.jobs.calibrate_job import (
    CalibrationStart,
    check_description,
    chosen_form,
    config_name,
    starting_configuration,
)

#: Columns' first capacity (samples); doubled whenever full.
INITIAL_CAPACITY = 1024


class Columns:
    """Named columns appended to cheaply: the arrays grow by doubling, so appending n samples in
    chunks costs O(n) copies in all; ``view(name)`` is the filled part (no copy)."""

    def __init__(self, dtypes: dict[str, Any], capacity: int = INITIAL_CAPACITY):
        self._data = {k: np.empty(capacity, dtype=d) for k, d in dtypes.items()}
        self._n = 0

    def __len__(self) -> int:
        return self._n

    def append(self, **columns: ArrayLike) -> None:
        """Append one chunk: every column, each of the same length."""
        arrays = {k: np.asarray(v).reshape(-1) for k, v in columns.items()}
        if set(arrays) != set(self._data):
            raise ValueError(f"expected the columns {sorted(self._data)}, got {sorted(arrays)}")
        sizes = {a.size for a in arrays.values()}
        if len(sizes) != 1:
            raise ValueError(f"columns of different lengths: {sorted(sizes)}")
        m = sizes.pop()
        if m == 0:
            return
        need = self._n + m
        cap = next(iter(self._data.values())).size
        if need > cap:
            cap = max(need, 2 * cap)
            for k, old in self._data.items():
                new = np.empty(cap, dtype=old.dtype)
                new[: self._n] = old[: self._n]
                self._data[k] = new
        for k, a in arrays.items():
            self._data[k][self._n : need] = a
        self._n = need

    def view(self, name: str) -> NDArray[Any]:
        return self._data[name][: self._n]

    def last(self, name: str) -> float:
        """The newest value of a column (-inf when empty)."""
        return float(self._data[name][self._n - 1]) if self._n else -math.inf


@dataclass(frozen=True)
class Estimate:
    """One re-fit. Parameters by calibrate's names (calibration.parameters.PARAMETERS, their
    units there: torsional_stiffness N m/rad, the friction moments N m, effectiveness factors
    1)."""

    #: The fitted parameters' least-squares values.
    values: dict[str, float]
    #: Their 95 % half-widths (least squares, calibration.fit): value +- ci95.
    ci95: dict[str, float]
    #: Every parameter the stick model evaluates (fitted, held, fixed by the form).
    theta: dict[str, float]
    #: Parameters held at their starting value, each with the reason (calibration.fit).
    held: dict[str, str]
    at_bound: list[str]
    #: Steady points and measured events fitted.
    points: int
    events: int
    #: Wall time of the fit alone (calibration.fit), s; and of the whole update (the run found
    #: from the columns, then the fit), s.
    fit_seconds: float
    update_seconds: float
    #: Residual evaluations of the least squares.
    nfev: int
    chi2_reduced: float
    dof: int
    #: Stamp (s) of the end of the newest settled setpoint plateau.
    stamp: float
    #: 1 for the first fit, then counting.
    number: int
    #: True when it started from the previous estimate.
    warm: bool

    def interval(self, name: str) -> tuple[float, float]:
        """The 95 % interval of a fitted parameter, in its unit."""
        v, c = self.values[name], self.ci95[name]
        return v - c, v + c

    @property
    def bounded(self) -> bool:
        """Every fitted parameter's interval is finite and positive."""
        return all(math.isfinite(c) and c > 0.0 for c in self.ci95.values()) and bool(self.ci95)


@dataclass
class _State:
    #: Tunnel samples (a prefix) whose plateaus were last looked at.
    horizon: int = -1
    points: int = 0
    run: Run | None = None
    fit: FitResult | None = None


class OnlineEstimate:
    """The rig's parameters re-identified as the run goes (see the module docstring).

    ``start``: what calibrate would start from (rollwing_ros.ros.jobs.calibrate_job
    .starting_configuration; :meth:`for_description` builds it from a /rig/description);
    ``description``: the rig's, checked against the start as calibrate checks a bag's, and used
    for the R30A's sign rule (rollwing_ros.calibration.direction); ``model_form``: a form's name
    (``auto``: calibrate's on bags) or a ModelForm; ``fit``: calibrate's --fit; ``window`` (s)
    and ``stuck_threshold`` (rad/s): calibrate's --window and --stuck-threshold.
    """

    def __init__(
        self,
        start: CalibrationStart,
        description: RigDescription | None = None,
        *,
        model_form: str | ModelForm = "auto",
        fit: str | None = None,
        window: float = 1.0,
        stuck_threshold: float = 0.05,
        name: str = "live",
    ):
        if not (window > 0.0 and stuck_threshold > 0.0):
            raise ValueError("window and stuck_threshold must be positive")
        self.start = start
        self.form = (
            chosen_form(model_form, fit, bags=True) if isinstance(model_form, str) else model_form
        )
        check_description(name, description, start.config, start.values, self.form.fit)
        self.description = description
        self.window, self.stuck_threshold, self.name = window, stuck_threshold, name
        #: The form's start from the configuration (what calibrate's first fit starts from).
        self.theta0 = self.form.start(start.start)
        self.tunnel = Columns({"stamp": float, "setpoint": float, "airspeed": float})
        self.r30a = Columns({"stamp": float, "roll_rate": float, "angle": float})
        self.wing = Columns({"stamp": float, "eta_te": float, "eta_le": float, "locked": bool})
        #: Indices of the last tunnel sample of each setpoint plateau that has ended.
        self._plateau_ends: list[int] = []
        self._state = _State()
        #: The current estimate (None: none yet, ``reason`` says why).
        self.estimate: Estimate | None = None
        self.reason = "no steady point yet"
        #: Every fit's wall time, s (``Estimate.fit_seconds``), in order.
        self.fit_times: list[float] = []

    @classmethod
    def for_description(
        cls,
        description: RigDescription | None,
        *,
        config: str | None = None,
        params_file: str | Path | None = None,
        **kwargs: Any,
    ) -> OnlineEstimate:
        """Started as calibrate starts for a bag with this description: its configuration (or
        ``config``, calibrate's --config) and ``params_file`` (--params-file) on top."""
        name = config_name(config, [description])
        return cls(starting_configuration(name, params_file), description, **kwargs)

    @property
    def fits(self) -> int:
        """How many fits have been made."""
        return len(self.fit_times)

    @property
    def run(self) -> Run | None:
        """The measured run of the last update that found one (calibration.measurements.Run)."""
        return self._state.run

    # ------------------------------------------------------------------ the streams
    def add_tunnel(self, stamps_s: ArrayLike, setpoint: ArrayLike, airspeed: ArrayLike) -> None:
        """/tunnel/state samples: stamps s, airspeed setpoints and airspeeds m/s."""
        base = max(len(self.tunnel) - 1, 0)  # from the last sample before: a change between
        self.tunnel.append(stamp=stamps_s, setpoint=setpoint, airspeed=airspeed)
        sp = self.tunnel.view("setpoint")[base:]
        self._plateau_ends.extend((np.nonzero(np.diff(sp) != 0.0)[0] + base).tolist())

    def add_r30a(self, stamps_s: ArrayLike, roll_rate_rep103: ArrayLike, angle: ArrayLike) -> None:
        """/r30a samples: stamps s, roll rates rad/s as published (REP 103), angles rad."""
        self.r30a.append(stamp=stamps_s, roll_rate=roll_rate_rep103, angle=angle)

    def add_wing(
        self, stamps_s: ArrayLike, eta_te: ArrayLike, eta_le: ArrayLike, spring_locked: ArrayLike
    ) -> None:
        """/wing/state samples: stamps s, surface rotations rad, the spring locked or not."""
        self.wing.append(stamp=stamps_s, eta_te=eta_te, eta_le=eta_le, locked=spring_locked)

    # ------------------------------------------------------------------ the fit
    def settled(self, final: bool = False) -> int:
        """How many tunnel samples lie in settled plateaus (a prefix); ``final``: the run is over,
        every sample counts (the last plateau ends with the data, as in a finished bag)."""
        if final:
            return len(self.tunnel)
        seen = min(self.r30a.last("stamp"), self.wing.last("stamp"))
        t = self.tunnel.view("stamp")
        for i in reversed(self._plateau_ends):
            if t[i] <= seen:
                return i + 1
        return 0

    def update(self, final: bool = False) -> Estimate | None:
        """Re-fit if a steady point has settled since the last fit; the current estimate (the
        same object when nothing was re-fitted), None while there is none (``reason`` says
        why). ``final``: the run is over (see :meth:`settled`)."""
        t0 = time.perf_counter()
        st = self._state
        horizon = self.settled(final)
        if horizon <= max(st.horizon, 0):  # nothing has settled since (or ever)
            return self.estimate
        st.horizon = horizon
        t = self.tunnel
        try:
            run = run_from_columns(
                self.name,
                TunnelColumns(
                    t.view("stamp")[:horizon],
                    t.view("setpoint")[:horizon],
                    t.view("airspeed")[:horizon],
                ),
                R30AColumns(
                    self.r30a.view("stamp"), self.r30a.view("roll_rate"), self.r30a.view("angle")
                ),
                WingColumns(
                    self.wing.view("stamp"),
                    self.wing.view("eta_te"),
                    self.wing.view("eta_le"),
                    self.wing.view("locked"),
                ),
                self.description,
                self.window,
                self.stuck_threshold,
            )
        except MeasurementError as err:
            self.reason = str(err)
            return self.estimate
        if len(run.points) == st.points:
            return self.estimate
        st.points, st.run = len(run.points), run
        if not any(p.direction != 0 for p in run.points) and not run.events:
            self.reason = "nothing to fit yet: no rolling steady point and no start or stop"
            return self.estimate
        warm = st.fit is not None and bool(st.fit.fitted)
        t1 = time.perf_counter()
        res = (
            self._warm_fit(run)
            if warm
            else fit_form(self.start.model, [run], self.start.start, self.form)
        )
        fit_s = time.perf_counter() - t1
        self.fit_times.append(fit_s)
        if not res.fitted:
            self.reason = f"nothing determined yet: {res.message}"
            return self.estimate
        st.fit = res
        self.reason = ""
        self.estimate = Estimate(
            values={n: float(res.values[n]) for n in res.fitted},
            ci95={n: float(res.ci95[n]) for n in res.fitted},
            theta=dict(res.values),
            held=dict(res.held),
            at_bound=list(res.at_bound),
            points=len(run.points),
            events=len(run.events),
            fit_seconds=fit_s,
            update_seconds=time.perf_counter() - t0,
            nfev=res.nfev,
            chi2_reduced=float(res.chi2_reduced),
            dof=int(res.dof),
            stamp=float(t.view("stamp")[horizon - 1]),
            number=(0 if self.estimate is None else self.estimate.number) + 1,
            warm=warm,
        )
        return self.estimate

    def _warm_fit(self, run: Run) -> FitResult:
        """calibration.fit.calibrate from the previous estimate's fitted values (the rest from
        the configuration's start), within the configuration's start's bounds."""
        prev = self._state.fit
        assert prev is not None
        form = self.form
        base = dict(self.start.start)
        base.update({n: prev.values[n] for n in prev.fitted})
        start = form.start(base)
        bounds = dict(form.bounds)
        for n in form.fit:
            p = PARAMETERS[n]
            if p.relative and start[n] != 0.0:
                lo, hi = bounds.get(n, (p.lo, p.hi))
                k = self.theta0[n] / start[n]
                bounds[n] = (lo * k, hi * k)
        res = calibrate(self.start.model, [run], start, form.fit, form.ties, bounds)
        res.start = dict(self.theta0)
        return res
