"""The discrete-time unsteady vortex lattice, A Gamma^{t+1} + B Gamma^t = T w^{t+1} (Eqs. 7, 9, 10).

Unknowns are ordered ``[g; h]``: the bound circulations g of the km x kn wing elements (strip by
strip, leading edge first), then the circulations h of the n_wake x kn wake elements. All are
normalised by cU. One step is d(tau) = dx, i.e. dt = dx/U: each wake vortex moves one element.

Wing rows (Eq. 7): the kernel sum over wing and wake equals the downwash at the collocation points.
Wake rows: the first wake element of a strip takes minus the change of that strip's bound
circulation (Kelvin), every other one takes its upstream neighbour's previous strength
(convection), and the last one also keeps ``relaxation`` times its own previous strength, which
stands in for the truncated far wake.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from rollwing_ros.aero.kernel import horseshoe_with_image, point_vortex_downwash
from rollwing_ros.aero.lattice import Lattice

FloatArray = NDArray[np.floating[Any]]

#: Columns of the transfer matrix T: w = T @ [alpha, roll_rate, eta_te, eta_le] (Eq. 10).
INPUTS = ("alpha", "roll_rate", "eta_te", "eta_le")


def kernel_matrix(lat: Lattice) -> FloatArray:
    """Kernel of every wing collocation point against every element, shape (n_wing, kn, kmm).

    Row i = strip n_i, element m_i (strip-major); the last two axes are the source strip and its
    kmm elements (wing then wake).
    """
    xc = lat.x_colloc
    xv = lat.x_vortex
    if lat.two_d:
        return point_vortex_downwash(xc[:, None], xv[None, :]).reshape(lat.km, 1, lat.kmm)
    ya, yb = lat.y_edges[:-1], lat.y_edges[1:]
    out = np.empty((lat.kn, lat.km, lat.kn, lat.kmm))
    # One collocation strip at a time: the temporaries stay small (whole-lattice broadcasting
    # spends most of its time allocating memory for large lattices).
    for n, ym in enumerate(lat.y_mid):
        out[n] = horseshoe_with_image(
            xc[:, None, None],
            ym,
            xv[None, None, :],
            ya[None, :, None],
            yb[None, :, None],
            lat.images,
        )
    return out.reshape(lat.n_wing, lat.kn, lat.kmm)


def transfer_matrix(lat: Lattice) -> FloatArray:
    """T of Eq. 10 on the wing rows, shape (n_wing, 4): columns T_alpha, -T_p, T_t, T_l.

    Downwash (positive down, normalised by U) w = alpha - p_bar y + eta_te T_t + eta_le T_l, with
    p_bar = p c/U the non-dimensional roll rate and y the distance from the roll axis (right wing
    rising for p > 0). Positive alpha is nose up, positive eta_te trailing edge down, positive
    eta_le leading edge up: each raises the local incidence, so each gives positive lift.
    A surface's effectiveness factor (ControlSurface.effectiveness, 1.0 in the paper's model)
    multiplies its column, and so every aerodynamic effect of its rotation; the lattice's
    lift_slope_factor (1.0 in the paper's model) multiplies the incidence columns, alpha's and p's.
    """
    t_alpha = np.full(lat.n_wing, lat.lift_slope_factor)
    t_p = np.zeros(lat.n_wing) if lat.two_d else np.repeat(lat.y_mid, lat.km)
    t_p = t_p * lat.lift_slope_factor
    t_te = lat.surface_weights(lat.te, leading=False).ravel()
    t_le = lat.surface_weights(lat.le, leading=True).ravel()
    if lat.te is not None:
        t_te = t_te * lat.te.effectiveness
    if lat.le is not None:
        t_le = t_le * lat.le.effectiveness
    return np.column_stack([t_alpha, -t_p, t_te, t_le])


def strip_sum_matrix(lat: Lattice) -> FloatArray:
    """Q_s, shape (kn, n_wing): total bound circulation of each strip."""
    return np.kron(np.eye(lat.kn), np.ones((1, lat.km)))


@dataclass
class VortexLattice:
    """Assembled aerodynamic operators of one lattice (Eq. 9, 10).

    Attributes:
        lattice: the geometry.
        k_wing: kernel of wing collocation points on wing elements, (n_wing, n_wing).
        k_wake: kernel on wake elements, (n_wing, kn * n_wake), wake strip-major.
        transfer: T of Eq. 10 (see :func:`transfer_matrix`).
    """

    lattice: Lattice
    k_wing: FloatArray
    k_wake: FloatArray
    transfer: FloatArray

    @classmethod
    def assemble(cls, lat: Lattice) -> VortexLattice:
        """Evaluate the kernels and transfer vectors for ``lat``."""
        k = kernel_matrix(lat)
        k_wing = np.ascontiguousarray(k[:, :, : lat.km].reshape(lat.n_wing, lat.n_wing))
        k_wake = np.ascontiguousarray(k[:, :, lat.km :].reshape(lat.n_wing, -1))
        return cls(lat, k_wing, k_wake, transfer_matrix(lat))

    def downwash(
        self, alpha: float = 0.0, roll_rate: float = 0.0, eta_te: float = 0.0, eta_le: float = 0.0
    ) -> FloatArray:
        """Right-hand side T w of Eq. 10 for the given inputs (roll_rate is p c/U)."""
        return self.transfer @ np.array([alpha, roll_rate, eta_te, eta_le], dtype=float)

    # -------------------------------------------------------------- Eq. 9 in full
    def system_matrices(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """A, B and the full T of Eq. 9, with unknowns ordered [g; h]."""
        lat = self.lattice
        nw, nk = lat.n_wing, lat.kn * lat.n_wake
        q = np.zeros((nk, nw))
        first = np.arange(lat.kn) * lat.n_wake
        q[first] = strip_sum_matrix(lat)
        s = shift_matrix(lat)
        a = np.block([[self.k_wing, self.k_wake], [q, np.eye(nk)]])
        b = np.block([[np.zeros((nw, nw)), np.zeros((nw, nk))], [-q, -s]])
        t = np.vstack([self.transfer, np.zeros((nk, self.transfer.shape[1]))])
        return a, b, t

    # -------------------------------------------------------------- steady state
    def steady_factor(self) -> tuple[FloatArray, FloatArray]:
        """LU factors for the steady problem.

        With Gamma^{t+1} = Gamma^t every wake row forces h = 0 (nothing is shed and the relaxed last
        element decays), so (A + B) Gamma = T w reduces exactly to k_wing g = T w.
        """
        return sla.lu_factor(self.k_wing, check_finite=False)

    def steady(self, rhs: FloatArray) -> FloatArray:
        """Steady bound circulation g for a right-hand side (or several, as columns)."""
        return sla.lu_solve(self.steady_factor(), rhs, check_finite=False)

    # -------------------------------------------------------------- time marching
    def marcher(self) -> Marcher:
        """A time-marching solver of Eq. 9 (see :class:`Marcher`)."""
        return Marcher.build(self)


def shift_matrix(lat: Lattice) -> FloatArray:
    """S: the wake's convection by one element and the relaxed last element (wake rows of B)."""
    nw = lat.n_wake
    one = np.eye(nw, k=-1)
    one[-1, -1] += lat.relaxation
    return np.kron(np.eye(lat.kn), one)


@dataclass
class Marcher:
    """Steps Eq. 9 with the wake eliminated exactly.

    Substituting the wake rows, h^{t+1} = u - Q g^{t+1} with u = S h^t + Q g^t, into the wing rows
    gives (K_wing - K_first Q_s) g^{t+1} = T w^{t+1} - K_wake u, where K_first are the kernel
    columns of the first wake element of each strip. The matrix on the left is factorised once.
    """

    model: VortexLattice
    lu: tuple[FloatArray, FloatArray]

    @classmethod
    def build(cls, model: VortexLattice) -> Marcher:
        """Factorise the wing-row matrix with the shed wake folded in."""
        lat = model.lattice
        first = np.arange(lat.kn) * lat.n_wake
        m = model.k_wing - model.k_wake[:, first] @ strip_sum_matrix(lat)
        return cls(model, sla.lu_factor(m, check_finite=False))

    def convect(self, g: FloatArray, h: FloatArray) -> FloatArray:
        """u = S h + Q g: the wake one step later, before the new shed circulation is subtracted."""
        lat = self.model.lattice
        hh = h.reshape(lat.kn, lat.n_wake)
        u = np.empty_like(hh)
        u[:, 1:] = hh[:, :-1]
        u[:, 0] = 0.0
        u[:, -1] += lat.relaxation * hh[:, -1]
        u[:, 0] += g.reshape(lat.kn, lat.km).sum(axis=1)
        return u.ravel()

    def step(self, g: FloatArray, h: FloatArray, rhs: FloatArray) -> tuple[FloatArray, FloatArray]:
        """One step: (g^t, h^t, T w^{t+1}) -> (g^{t+1}, h^{t+1})."""
        lat = self.model.lattice
        u = self.convect(g, h)
        g_new = sla.lu_solve(self.lu, rhs - self.model.k_wake @ u, check_finite=False)
        shed = g_new.reshape(lat.kn, lat.km).sum(axis=1)
        h_new = u.reshape(lat.kn, lat.n_wake).copy()
        h_new[:, 0] -= shed
        return g_new, h_new.ravel()

    def step_response(self, rhs: FloatArray, n_steps: int) -> FloatArray:
        """Bound circulations after a step input at tau = 0 from rest, shape (n_steps + 1, n_wing).

        Row 0 is the state before the step (zero); row k is the state at tau = k dx.
        """
        lat = self.model.lattice
        g: FloatArray = np.zeros(lat.n_wing)
        h: FloatArray = np.zeros(lat.kn * lat.n_wake)
        out = np.zeros((n_steps + 1, lat.n_wing))
        for k in range(1, n_steps + 1):
            g, h = self.step(g, h, rhs)
            out[k] = g
        return out
