"""Pressure and loads from the bound circulation: Eq. 11 (pressure), Eqs. 12-15 (D and C vectors)
and Eqs. 19-22 (local and total lift), all non-dimensional.

Delta p is normalised by rho U^2; local coefficients by (1/2) rho U^2 c (lift) and
(1/2) rho U^2 c^2 (moment); moments and rolling moments of Eqs. 12-15 by rho U^2 c^3.
Loads act at the vortex points (quarter points of the elements).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from rollwing_ros.aero.lattice import Lattice

FloatArray = NDArray[np.floating[Any]]


def pressure(lat: Lattice, g_new: FloatArray, g_old: FloatArray | None = None) -> FloatArray:
    """Eq. 11: Delta p_j = (c/dx) [ (G_j^{t+1} + G_j^t)/2 + sum_{i<=j} (G_i^{t+1} - G_i^t) ].

    The sum runs from the leading edge along each strip. Returns shape (kn, km). With
    ``g_old`` omitted the flow is steady (G^t = G^{t+1}).
    """
    gn = np.asarray(g_new, float).reshape(lat.kn, lat.km)
    go = gn if g_old is None else np.asarray(g_old, float).reshape(lat.kn, lat.km)
    return (0.5 * (gn + go) + np.cumsum(gn - go, axis=1)) / lat.dx


def local_lift_coefficient(lat: Lattice, dp: FloatArray) -> FloatArray:
    """Eqs. 19-20: C_l,local(y_n) = L_local / ((1/2) rho U^2 c) = 2 sum_m Delta p dx, per strip."""
    return 2.0 * dp.sum(axis=1) * lat.dx


def local_moment_coefficient(lat: Lattice, dp: FloatArray, x_ref: float) -> FloatArray:
    """Local pitching-moment coefficient about x_ref/c, nose up positive, per strip."""
    arm = lat.x_vortex[: lat.km] - x_ref
    return -2.0 * (dp * arm[None, :]).sum(axis=1) * lat.dx


def total_lift_coefficient(lat: Lattice, cl_local: FloatArray) -> float:
    """Eqs. 21-22: C_L = sum_n C_l,local Delta y / (l/c), i.e. on the right wing's area l c."""
    if lat.two_d:
        return float(cl_local[0])
    return float(cl_local.sum() * lat.dy / lat.span)


def _reverse_cumsum(a: FloatArray) -> FloatArray:
    return np.cumsum(a[..., ::-1], axis=-1)[..., ::-1]


def _load_vectors(lat: Lattice, weight: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Coefficients of G^{t+1} and G^t in sum_n sum_m weight_nm [ (G'+G)/2 + sum_{i<=m}(G'-G) ] dy.

    Element (n, m) appears in its own term with 1/2 and in the sums of every m' >= m.
    """
    dy = 1.0 if lat.two_d else lat.dy
    tail = _reverse_cumsum(weight)
    return ((0.5 * weight + tail) * dy).ravel(), ((0.5 * weight - tail) * dy).ravel()


def moment_vectors(lat: Lattice, x_e: float) -> tuple[FloatArray, FloatArray]:
    """Eqs. 12-13: (D2, D1) with D2.G^{t+1} + D1.G^t = integral of Delta p (x - x_e) dx dy.

    That integral is the aerodynamic moment about the elastic axis, *nose down* positive, so the
    torsion equation reads K_alpha_bar alpha + D2.G^{t+1} + D1.G^t = 0.
    """
    arm = np.broadcast_to(lat.x_vortex[: lat.km] - x_e, (lat.kn, lat.km))
    return _load_vectors(lat, np.asarray(arm, float))


def roll_vectors(lat: Lattice) -> tuple[FloatArray, FloatArray]:
    """Eqs. 14-15: (C2, C1) with C2.G^{t+1} + C1.G^t = integral of y Delta p dx dy over the right wing.

    This is the right wing's rolling moment about the fuselage axis (positive raising the right
    wing, i.e. driving p > 0); with antisymmetric loading the left wing adds as much again.
    """
    if lat.two_d:
        raise ValueError("a 2-D airfoil has no rolling moment")
    arm = np.broadcast_to(lat.y_mid[:, None], (lat.kn, lat.km))
    return _load_vectors(lat, np.asarray(arm, float))
