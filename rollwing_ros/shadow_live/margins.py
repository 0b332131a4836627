"""How far the tunnel is from the wing's reversal and divergence speeds, under an estimate.

Both speeds are the existing steady model's (rollwing_ros.aeroelastic.steady), evaluated at the
estimate's parameters through the stick model's H (rollwing_ros.calibration.stick_model
.StickModel.H: the effectiveness factors on the surfaces' columns, the lift-slope factor on the
incidence's, the elastic axis), and turned into airspeeds by the rig configuration with the
estimate's stiffness (RigConfig.airspeed_at: lambda = rho U^2 c^3 / K_alpha, Eq. 23):

* **reversal** (``steady.reversal_lambda``, Eq. 23 without friction): the airspeed at which the
  flexible wing's steady roll rate changes sign at the given surfaces (it depends on the
  gearing eta_le / eta_te, not on the size of the rotation); none when both surfaces are at 0;
* **divergence** (``steady.divergence_lambda``, the wing held, p = 0): where the torsional
  stiffness is cancelled. The held wing's, as the twin's rig trips on it whether the wing rolls
  or not (rollwing_ros.rig.rig.Rig: with roll inertia the torsion sees p held); the paper's
  zero-inertia wing rolling freely diverges higher (``rolling=True``).

With the spring locked the wing is rigid: it neither twists, reverses nor diverges (both None).

**None** stands for "no such speed below the tunnel's top speed" (``top_speed``, m/s: the
tunnel's ``tunnel.max_speed`` unless given; ``math.inf``: no cap): a speed the model does not
have at all, or one above what the tunnel can reach. A margin is the speed minus the measured
airspeed (m/s; positive below the speed, negative beyond it), None with its speed.

**Intervals** (95 %) propagate the estimate's least-squares ci95 by evaluating at the corners of
the box of the fitted parameters the speed depends on (the stiffness, the effectiveness factors,
the lift-slope factor and the elastic axis, whichever were fitted), taking the least and
greatest: at fixed lambda U is proportional to sqrt(K_alpha), so the stiffness's ends bound it,
and the box ignores correlations (wider than the linearised interval, never narrower). The
divergence depends on no surface, so only the stiffness (and the lift slope and elastic axis if
fitted) enters it. None when the speed is; an end above ``top_speed`` is kept as it is.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass

from rollwing_ros.aeroelastic.steady import divergence_lambda, reversal_lambda
from rollwing_ros.calibration.parameters import ELASTIC_AXIS, LE, LIFT_SLOPE, STIFFNESS, TE
from rollwing_ros.calibration.stick_model import StickModel
from rollwing_ros.interfaces.rig_description import RigDescription
from rollwing_ros.ros.jobs.calibrate_job import CalibrationStart
from rollwing_ros.shadow_live.estimate import Estimate

#: The parameters H and the airspeed depend on, whose intervals are propagated.
INTERVAL_PARAMETERS = (STIFFNESS, TE, LE, LIFT_SLOPE, ELASTIC_AXIS)


@dataclass(frozen=True)
class Margins:
    """Speeds and margins, m/s (see the module docstring for None)."""

    #: The measured airspeed the margins are from.
    airspeed: float
    reversal_speed: float | None
    reversal_interval: tuple[float, float] | None
    #: reversal_speed - airspeed.
    reversal_margin: float | None
    divergence_speed: float | None
    divergence_interval: tuple[float, float] | None
    #: divergence_speed - airspeed.
    divergence_margin: float | None
    #: The cap above which a speed is reported as None.
    top_speed: float
    spring_locked: bool


class MarginModel:
    """Reversal and divergence speeds of one rig geometry (``model``: the stick model calibrate
    fits, shared with rollwing_ros.shadow_live.estimate) at any parameters."""

    def __init__(self, model: StickModel, top_speed: float = math.inf, rolling: bool = False):
        if not top_speed > 0.0:
            raise ValueError(f"top_speed must be positive (got {top_speed})")
        self.model = model
        self.cfg = model.cfg
        self.top_speed = float(top_speed)
        self.rolling = rolling

    @classmethod
    def of(
        cls,
        start: CalibrationStart,
        description: RigDescription | None = None,
        top_speed: float | None = None,
    ) -> MarginModel:
        """On calibrate's start (rollwing_ros.ros.jobs.calibrate_job.starting_configuration),
        capped at ``top_speed``, else the description's ``tunnel.max_speed``, else the
        configuration's."""
        if top_speed is None:
            top_speed = start.twin.tunnel.max_speed
            recorded = (description.parameters if description else {}).get("tunnel.max_speed")
            if isinstance(recorded, int | float) and not isinstance(recorded, bool):
                top_speed = float(recorded)
        return cls(start.model, top_speed)

    def _speed(self, lam: float, stiffness: float) -> float:
        if not math.isfinite(lam):
            return math.inf
        return self.cfg.with_(torsional_stiffness=stiffness).airspeed_at(lam)

    def speeds(
        self, theta: Mapping[str, float], eta_te: float, eta_le: float
    ) -> tuple[float, float]:
        """Reversal and divergence speeds (m/s; inf: none at all, whatever the cap) of the
        flexible wing at the parameters ``theta`` (calibrate's names) and surfaces (rad)."""
        th = dict(theta)
        h = self.model.H(th)
        k = th[STIFFNESS]
        return (
            self._speed(reversal_lambda(h, eta_te, eta_le), k),
            self._speed(divergence_lambda(h, self.rolling), k),
        )

    def _capped(self, u: float) -> float | None:
        return u if math.isfinite(u) and u <= self.top_speed else None

    def margins(
        self,
        theta: Mapping[str, float],
        airspeed: float,
        eta_te: float,
        eta_le: float,
        spring_locked: bool = False,
        ci95: Mapping[str, float] | None = None,
    ) -> Margins:
        """The speeds and the margins to them from the measured ``airspeed`` (m/s), at the
        parameters ``theta`` with their 95 % half-widths ``ci95`` (None or empty: no
        intervals), the surfaces ``eta_te``, ``eta_le`` (rad) and the spring."""
        top = self.top_speed
        if spring_locked:
            return Margins(airspeed, None, None, None, None, None, None, top, True)
        u_r, u_d = self.speeds(theta, eta_te, eta_le)
        rev, div = self._capped(u_r), self._capped(u_d)
        rev_iv = div_iv = None
        if ci95 and (rev is not None or div is not None):
            rev_iv, div_iv = self._intervals(theta, ci95, eta_te, eta_le)
        return Margins(
            airspeed,
            rev,
            rev_iv if rev is not None else None,
            None if rev is None else rev - airspeed,
            div,
            div_iv if div is not None else None,
            None if div is None else div - airspeed,
            top,
            False,
        )

    def for_estimate(
        self,
        estimate: Estimate,
        airspeed: float,
        eta_te: float,
        eta_le: float,
        spring_locked: bool = False,
    ) -> Margins:
        """:meth:`margins` at an estimate's parameters and intervals."""
        return self.margins(estimate.theta, airspeed, eta_te, eta_le, spring_locked, estimate.ci95)

    def _intervals(
        self,
        theta: Mapping[str, float],
        ci95: Mapping[str, float],
        eta_te: float,
        eta_le: float,
    ) -> tuple[tuple[float, float] | None, tuple[float, float] | None]:
        names = [n for n in INTERVAL_PARAMETERS if n in ci95 and math.isfinite(ci95[n])]
        rev: list[float] = []
        div: list[float] = []
        for signs in itertools.product((-1.0, 1.0), repeat=len(names)):
            th = dict(theta)
            for n, s in zip(names, signs, strict=True):
                th[n] = theta[n] + s * ci95[n]
            if th[STIFFNESS] <= 0.0:
                continue
            u_r, u_d = self.speeds(th, eta_te, eta_le)  # (u_d does not depend on the surfaces)
            rev.append(u_r)
            div.append(u_d)

        def span(v: list[float]) -> tuple[float, float] | None:
            # an end where the speed goes away (inf) leaves the interval open above: None
            return (min(v), max(v)) if v and all(math.isfinite(x) for x in v) else None

        return span(rev), span(div)
