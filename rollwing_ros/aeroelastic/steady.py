"""Steady aeroelastic equilibrium of the rolling wing with dry friction (Eqs. 5, 6, 13, 15 with
Gamma^{t+1} = Gamma^t), solved directly and exactly, vectorised over lambda.

With the wake steady (it vanishes), the bound circulation is g = K^{-1} T u for the inputs
u = (alpha, p_bar, eta_te, eta_le), p_bar = p c/U, so the aerodynamic torsion moment (nose down)
and the right wing's rolling moment, both on rho U^2 c^3, are H u with the 2 x 4 matrix
H = [D; C] K^{-1} T, D = D1 + D2, C = C1 + C2. The two equations are then

    K_bar alpha + H_0 . u = 0            (torsion, Eq. 13; K_bar = 1/lambda; alpha = 0 if locked)
    H_1 . u = M_d_bar sgn(p)             (roll, Eq. 15)

and the stick rule (text after Eq. 25) is exact: with p = 0, if |H_1 . u| <= M_d_bar the wing stays
stuck; otherwise it rolls with the friction moment opposing the roll.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rollwing_ros.aero import loads
from rollwing_ros.aero.lattice import Lattice
from rollwing_ros.aero.uvlm import VortexLattice

FloatArray = NDArray[np.floating[Any]]


@dataclass(frozen=True)
class SteadySolution:
    """Arrays over lambda (all non-dimensional).

    Attributes:
        lam: lambda = rho U^2 c^3 / K_alpha.
        alpha: elastic twist, rad (0 when the spring is locked).
        p_bar: roll rate p c/U (positive raises the right wing).
        helix: p l/U, the paper's roll-rate measure.
        stuck: friction holds the wing (p = 0).
        moment_at_rest: right wing's aerodynamic rolling moment at p = 0, on rho U^2 c^3.
        diverged: beyond torsional divergence: no stable static equilibrium (alpha, p are NaN).
    """

    lam: FloatArray
    alpha: FloatArray
    p_bar: FloatArray
    helix: FloatArray
    stuck: NDArray[np.bool_]
    moment_at_rest: FloatArray
    diverged: NDArray[np.bool_]


def rest_state(
    h: FloatArray, kbar: FloatArray, b: FloatArray, spring_locked: bool
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The wing held at p = 0 (Eq. 13 with p_bar = 0): twist, the right wing's rolling moment at
    rest (Eq. 24, on rho U^2 c^3) and the effective torsional stiffness K_bar + H00 (inf locked).

    ``h`` is the 2 x 4 matrix H, ``kbar`` = 1/lambda, ``b`` = H[:, 2:] . (eta_te, eta_le)."""
    if spring_locked:
        k_eff = np.full_like(kbar, np.inf)
        alpha = np.zeros_like(kbar)
    else:
        k_eff = kbar + h[0, 0]
        alpha = -b[0] / k_eff
    return alpha, b[1] + h[1, 0] * alpha, k_eff


def rolling_state(
    h: FloatArray, k_eff: FloatArray, b: FloatArray, m_fric: ArrayLike, spring_locked: bool
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The steadily rolling wing (Eqs. 13, 15 with the friction moment ``m_fric`` = M_d_bar
    sgn(p) on the roll): twist, p_bar and the rolling torsional stiffness (divergence at <= 0)."""
    if spring_locked:
        p_roll = (m_fric - b[1]) / h[1, 1]
        return np.zeros_like(p_roll), p_roll, np.full_like(p_roll, np.inf)
    det = k_eff * h[1, 1] - h[0, 1] * h[1, 0]
    # Cramer on [[k_eff, H01], [H10, H11]] [alpha, p] = [-b0, m_fric - b1]
    rhs0, rhs1 = -b[0], m_fric - b[1]
    alpha = (rhs0 * h[1, 1] - h[0, 1] * rhs1) / det
    p_roll = (k_eff * rhs1 - h[1, 0] * rhs0) / det
    return alpha, p_roll, k_eff - h[0, 1] * h[1, 0] / h[1, 1]


class SteadyAeroelastic:
    """The steady aeroelastic model of one lattice and elastic axis."""

    def __init__(self, lattice: Lattice, elastic_axis: float, model: VortexLattice | None = None):
        self.lattice = lattice
        self.elastic_axis = float(elastic_axis)
        self.aero = model if model is not None else VortexLattice.assemble(lattice)
        d2, d1 = loads.moment_vectors(lattice, elastic_axis)
        c2, c1 = loads.roll_vectors(lattice)
        g = self.aero.steady(self.aero.transfer)  # (n_wing, 4): circulation per unit input
        #: H[0]: torsion moment (nose down), H[1]: rolling moment, per unit input (alpha, p_bar, eta_te, eta_le).
        self.H = np.vstack([(d2 + d1) @ g, (c2 + c1) @ g])

    @property
    def span_over_chord(self) -> float:
        """l/c, to convert p c/U into p l/U."""
        return self.lattice.span

    def divergence_lambda(self, rolling: bool) -> float:
        """lambda at which the torsional stiffness is cancelled (inf if never):
        :func:`divergence_lambda` of this model's H."""
        return divergence_lambda(self.H, rolling)

    def solve(
        self,
        lam: ArrayLike,
        eta_te: float,
        eta_le: float,
        friction: ArrayLike = 0.0,
        spring_locked: bool = False,
    ) -> SteadySolution:
        """Steady state for each lambda, with the exact stick/slip decision.

        Args:
            lam: lambda values (> 0).
            eta_te, eta_le: control-surface rotations, rad.
            friction: M_d_bar = M_d / (rho U^2 c^3), scalar or one per lambda.
            spring_locked: the rigid case (alpha = 0).
        """
        lam_a = np.atleast_1d(np.asarray(lam, float))
        if np.any(~np.isfinite(lam_a)) or np.any(lam_a <= 0.0):
            raise ValueError("lambda must be positive and finite")
        fr = np.broadcast_to(np.asarray(friction, float), lam_a.shape)
        if np.any(fr < 0.0) or np.any(~np.isfinite(fr)):
            raise ValueError("friction M_d_bar must be >= 0 and finite")
        h = self.H
        b = h[:, 2] * eta_te + h[:, 3] * eta_le  # moments of the surfaces alone
        kbar = 1.0 / lam_a
        alpha_rest, m_rest, k_eff = rest_state(h, kbar, b, spring_locked)
        stuck = np.abs(m_rest) <= fr
        m_fric = fr * np.sign(m_rest)
        alpha_roll, p_roll, stiff_roll = rolling_state(h, k_eff, b, m_fric, spring_locked)
        alpha = np.where(stuck, alpha_rest, alpha_roll)
        p_bar = np.where(stuck, 0.0, p_roll)
        diverged = np.where(stuck, k_eff <= 0.0, stiff_roll <= 0.0)
        alpha = np.where(diverged, np.nan, alpha)
        p_bar = np.where(diverged, np.nan, p_bar)
        m_rest = np.where(~spring_locked & (k_eff <= 0.0), np.nan, m_rest)
        return SteadySolution(
            lam_a, alpha, p_bar, p_bar * self.span_over_chord, stuck & ~diverged, m_rest, diverged
        )

    def reversal_lambda(self, eta_te: float, eta_le: float) -> float:
        """lambda_R: where p l/U = 0 without friction (Eq. 23), inf if the wing never reverses:
        :func:`reversal_lambda` of this model's H."""
        return reversal_lambda(self.H, eta_te, eta_le)


def divergence_lambda(h: FloatArray, rolling: bool) -> float:
    """lambda at which the torsional stiffness is cancelled (inf if never), for the 2 x 4 matrix
    H (:class:`SteadyAeroelastic`; rollwing_ros.calibration.stick_model.StickModel.H at other
    parameters).

    Stuck (p = 0): K_bar + H00 = 0. Rolling freely: K_bar + H00 - H01 H10 / H11 = 0.
    """
    k_crit = -(h[0, 0] - h[0, 1] * h[1, 0] / h[1, 1]) if rolling else -h[0, 0]
    return float(1.0 / k_crit) if k_crit > 0.0 else float("inf")


def reversal_lambda(h: FloatArray, eta_te: float, eta_le: float) -> float:
    """lambda_R: where p l/U = 0 without friction (Eq. 23), inf if the wing never reverses, for
    the 2 x 4 matrix H (as :func:`divergence_lambda`).

    p_bar is a ratio of affine functions of K_bar = 1/lambda, so its zero is found in closed
    form: the numerator (k_eff H11 ... ) vanishes at one K_bar.
    """
    b0 = h[0, 2] * eta_te + h[0, 3] * eta_le
    b1 = h[1, 2] * eta_te + h[1, 3] * eta_le
    # p numerator: (K_bar + H00)(-b1) + H10 b0 = 0  ->  K_bar = H10 b0 / b1 - H00
    if b1 == 0.0:
        return float("inf")
    k_r = h[1, 0] * b0 / b1 - h[0, 0]
    return float(1.0 / k_r) if k_r > 0.0 else float("inf")
