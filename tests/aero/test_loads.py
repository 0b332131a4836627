"""Pressure and loads (Eqs. 11-15, 19-22): load vectors against direct pressure integrals, signs."""

from __future__ import annotations

import numpy as np
import pytest

from rollwing_ros.aero import loads
from rollwing_ros.aero.uvlm import VortexLattice


def test_te_surface_moment_is_nose_down(airfoil_model: VortexLattice) -> None:
    lat = airfoil_model.lattice
    dp = loads.pressure(lat, airfoil_model.steady(airfoil_model.downwash(eta_te=1.0)))
    assert loads.local_moment_coefficient(lat, dp, 0.25)[0] < 0.0


def test_load_vectors_match_pressure_integrals(wing_model: VortexLattice) -> None:
    """D2, D1, C2, C1 (Eqs. 12-15) equal direct integrals of the Eq. 11 pressure."""
    m = wing_model
    lat = m.lattice
    rng = np.random.default_rng(1)
    g_old, g_new = rng.normal(size=lat.n_wing), rng.normal(size=lat.n_wing)
    dp = loads.pressure(lat, g_new, g_old)
    d2, d1 = loads.moment_vectors(lat, 0.3)
    arm = lat.x_vortex[: lat.km] - 0.3
    assert d2 @ g_new + d1 @ g_old == pytest.approx(
        float((dp * arm).sum() * lat.dx * lat.dy), rel=1e-12
    )
    c2, c1 = loads.roll_vectors(lat)
    roll = float((dp.sum(axis=1) * lat.y_mid).sum() * lat.dx * lat.dy)
    assert c2 @ g_new + c1 @ g_old == pytest.approx(roll, rel=1e-12)
