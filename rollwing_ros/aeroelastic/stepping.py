"""Time marching of the aeroelastic state space: the full-order stepper (Eq. 16), the interface it
shares with the reduced-order one (Eq. 17, rollwing_ros.aeroelastic.rom) and the paper's
zero-inertia step (Eq. 16's torsion and roll rows with the stick rule).

Both steppers subclass :class:`AeroStepper`, which holds the predict/commit guard.
``predict(eta_te, eta_le)`` returns the aerodynamic torsion moment (nose down, about x_e) and the
right wing's rolling moment at step t+1, on rho U^2 c^3, as affine functions of the still unknown
alpha^{t+1} and p_bar^{t+1}; the caller decides those (the paper's zero-inertia equations here,
the rig's rolling dynamics in the twin) and commits them. ``rescale`` keeps the physical
circulation when the airspeed changes between steps.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from rollwing_ros.aero import loads
from rollwing_ros.aero.uvlm import VortexLattice, strip_sum_matrix
from rollwing_ros.aeroelastic.kernels import as_float_arrays, fo_commit, fo_predict

FloatArray = NDArray[np.floating[Any]]


class AffineMoments(NamedTuple):
    """Torsion T = t0 + t_alpha alpha + t_p p_bar and roll R = r0 + r_alpha alpha + r_p p_bar."""

    t0: float
    t_alpha: float
    t_p: float
    r0: float
    r_alpha: float
    r_p: float


class AeroStepper(ABC):
    """What a rig or a solver needs of an unsteady aerodynamic model, and the predict/commit guard.

    A step is ``predict`` then ``commit``: ``commit`` without a ``predict`` since the last step (or
    reset) is refused. A stepper implements ``_clear``, ``_predict_rest`` and ``_advance``; its
    moments' slopes in alpha^{t+1} and p_bar^{t+1} are constant, ``_affine`` = (t_alpha, t_p,
    r_alpha, r_p). ``kernel_arrays`` hands the state and operators to the compiled rig loop
    (rollwing_ros.rig.loop), ``placeholder_kernel_arrays`` arrays of the same layout and types for
    the loop's slot of the model form not in use.
    """

    _affine: tuple[float, float, float, float]
    _predicted: bool = False

    def reset(self) -> None:
        """Back to rest: no circulation anywhere."""
        self._clear()
        self._predicted = False

    def predict(self, eta_te: float, eta_le: float) -> AffineMoments:
        """Moments at t+1 as affine functions of alpha^{t+1}, p_bar^{t+1}."""
        t0, r0 = self._predict_rest(eta_te, eta_le)
        self._predicted = True
        ta, tp, ra, rp = self._affine
        return AffineMoments(t0, ta, tp, r0, ra, rp)

    def commit(self, alpha: float, p_bar: float) -> None:
        """Advance one step with the chosen alpha^{t+1}, p_bar^{t+1} (after predict)."""
        if not self._predicted:
            raise RuntimeError("commit() needs a predict() first")
        self._advance(alpha, p_bar)
        self._predicted = False

    @abstractmethod
    def rescale(self, factor: float) -> None:
        """Multiply every circulation by ``factor`` (U_old/U_new when the airspeed changes)."""

    @abstractmethod
    def kernel_arrays(self) -> tuple[Any, ...]:
        """State and operators in the order the compiled rig loop takes them (shared, not copied)."""

    @staticmethod
    @abstractmethod
    def placeholder_kernel_arrays() -> tuple[Any, ...]:
        """Smallest arrays of kernel_arrays' layout, dtypes and dimensions."""

    @abstractmethod
    def _clear(self) -> None:
        """Zero the state."""

    @abstractmethod
    def _predict_rest(self, eta_te: float, eta_le: float) -> tuple[float, float]:
        """(torsion, roll) at t+1 for alpha^{t+1} = p_bar^{t+1} = 0, on rho U^2 c^3."""

    @abstractmethod
    def _advance(self, alpha: float, p_bar: float) -> None:
        """The step itself, after ``_predict_rest`` at the same t."""


class FullOrderStepper(AeroStepper):
    """Eq. 16 with the wake eliminated exactly and only the needed projections of Gamma kept.

    The wing circulation enters the equations only through D2.g, D1.g, C2.g, C1.g and the strip
    sums Q_s g (which feed the wake), so those rows R are precomputed as R M^{-1} and
    R M^{-1} K_wake (see :class:`rollwing_ros.aero.uvlm.Marcher`). The state is
    s = [h; Q_s g; D1.g; C1.g]; convection u = S h + Q (Q_s g) is an index map, and the new
    projections are y = P_eta eta - (P_wake G) s + P_alpha alpha + P_p p_bar with G the convection:
    one (4 + kn) x len(s) product a step. Identical to stepping the full Eq. 16.
    """

    def __init__(self, model: VortexLattice, elastic_axis: float):
        lat = model.lattice
        self.lattice = lat
        marcher = model.marcher()
        d2, d1 = loads.moment_vectors(lat, elastic_axis)
        c2, c1 = loads.roll_vectors(lat)
        rows = np.vstack([d2, c2, d1, c1, strip_sum_matrix(lat)])
        # P = R M^{-1}  <=>  M^T P^T = R^T
        p = sla.lu_solve(marcher.lu, rows.T, trans=1, check_finite=False).T
        nk, kn = lat.kn * lat.n_wake, lat.kn
        self._nk = nk
        # Convection as an index map on s: u[i] = s[src[i]] (+ relaxation * s[i] on last elements).
        idx = np.arange(nk).reshape(kn, lat.n_wake)
        src = np.empty((kn, lat.n_wake), dtype=np.intp)
        src[:, 1:] = idx[:, :-1]
        src[:, 0] = nk + np.arange(kn)
        self._src = src.ravel()
        self._last = idx[:, -1].copy()
        self._first = idx[:, 0].copy()
        g = np.zeros((nk, nk + kn + 2))
        g[np.arange(nk), self._src] = 1.0
        g[self._last, self._last] += lat.relaxation
        self._p_state = np.ascontiguousarray(-(p @ model.k_wake) @ g)
        p_in = p @ model.transfer
        self._p_alpha, self._p_p, self._p_te, self._p_le = as_float_arrays(*p_in.T)
        self._affine = (float(p_in[0, 0]), float(p_in[0, 1]), float(p_in[1, 0]), float(p_in[1, 1]))
        self.reset()

    def _clear(self) -> None:
        self.s: FloatArray = np.zeros(self._nk + self.lattice.kn + 2)
        self._y0: FloatArray = np.zeros(4 + self.lattice.kn)
        self._u: FloatArray = np.zeros(self._nk)

    def _predict_rest(self, eta_te: float, eta_le: float) -> tuple[float, float]:
        t0, r0 = fo_predict(self.s, self._p_state, self._p_te, self._p_le, eta_te, eta_le, self._y0)
        return t0, r0

    def _advance(self, alpha: float, p_bar: float) -> None:
        fo_commit(
            self.s,
            self._y0,
            self._p_alpha,
            self._p_p,
            alpha,
            p_bar,
            self._src,
            self._last,
            self._first,
            self.lattice.relaxation,
            self._u,
        )

    def rescale(self, factor: float) -> None:
        self.s *= factor

    def kernel_arrays(self) -> tuple[Any, ...]:
        """(s, P_state, P_te, P_le, P_alpha, P_p, src, last, first, y0, u): see
        rollwing_ros.aeroelastic.kernels.fo_predict and fo_commit."""
        return (
            self.s,
            self._p_state,
            self._p_te,
            self._p_le,
            self._p_alpha,
            self._p_p,
            self._src,
            self._last,
            self._first,
            self._y0,
            self._u,
        )

    @staticmethod
    def placeholder_kernel_arrays() -> tuple[Any, ...]:
        """Smallest arrays of kernel_arrays' layout, dtypes and dimensions (so the compiled loop
        keeps one signature), for a rig that runs the other model form."""
        i1, z1 = np.zeros(1, dtype=np.intp), np.zeros(1)
        return (
            np.zeros(3),
            np.zeros((1, 3)),
            z1,
            z1,
            np.zeros(5),
            np.zeros(5),
            i1,
            i1,
            i1,
            np.zeros(5),
            z1,
        )


@dataclass(frozen=True)
class PaperStep:
    """Result of one step of the paper's zero-inertia equations."""

    alpha: float
    p_bar: float
    stuck: bool
    roll_moment: float


def solve_zero_inertia(
    m: AffineMoments, k_bar: float, friction: float, spring_locked: bool
) -> PaperStep:
    """alpha^{t+1}, p^{t+1} from Eq. 16's torsion and roll rows with the stick rule.

    Torsion: K_bar alpha + T(alpha, p) = 0 (alpha = 0 when locked). Roll: R(alpha, p) = M_d_bar
    sgn(p). First p = 0 is tried; if |R| <= M_d_bar the wing stays stuck (text after Eq. 25),
    otherwise the friction opposes the roll the aerodynamic moment drives.
    """
    alpha0 = 0.0 if spring_locked else -m.t0 / (k_bar + m.t_alpha)
    r0 = m.r0 + m.r_alpha * alpha0
    if abs(r0) <= friction:
        return PaperStep(alpha0, 0.0, True, r0)
    f = friction * np.sign(r0)
    if spring_locked:
        return PaperStep(0.0, (f - m.r0) / m.r_p, False, f)
    # [[k_bar + t_alpha, t_p], [r_alpha, r_p]] [alpha, p] = [-t0, f - r0], by Cramer's rule.
    k = k_bar + m.t_alpha
    det = k * m.r_p - m.t_p * m.r_alpha
    alpha = (-m.t0 * m.r_p - m.t_p * (f - m.r0)) / det
    p = (k * (f - m.r0) + m.r_alpha * m.t0) / det
    return PaperStep(alpha, p, False, f)


def march_to_steady(
    stepper: AeroStepper,
    k_bar: float,
    eta_te: float,
    eta_le: float,
    friction: float = 0.0,
    spring_locked: bool = False,
    tol: float = 1e-10,
    max_steps: int = 20000,
    min_steps: int = 3000,
) -> tuple[PaperStep, int]:
    """March the paper's equations from rest (p = 0) until alpha and p stop changing.

    Returns the final step and the number of steps. Converged when both change by less than
    ``tol`` (absolute, rad and p c/U) over 50 steps, after at least ``min_steps``: the relaxed
    last wake element decays by only 0.992 a step and, being far, moves alpha and p slowly, so a
    change test alone stops too early (3000 steps take it down by 3e-11).
    """
    stepper.reset()
    hist: list[PaperStep] = []
    window = 50
    for k in range(1, max_steps + 1):
        m = stepper.predict(eta_te, eta_le)
        s = solve_zero_inertia(m, k_bar, friction, spring_locked)
        stepper.commit(s.alpha, s.p_bar)
        hist.append(s)
        if k > max(window, min_steps):
            old = hist[-window - 1]
            if abs(s.alpha - old.alpha) < tol and abs(s.p_bar - old.p_bar) < tol:
                return s, k
    return hist[-1], max_steps
