"""Thin-airfoil references (Glauert) and Wagner's function at values known in closed form."""

from __future__ import annotations

import numpy as np
import pytest

from rollwing_ros.aero import thin_airfoil as ta


def test_a_flap_of_the_whole_chord_is_the_plate_at_incidence() -> None:
    # theta_h = 0: 2 (pi - 0 + 0) = 2 pi, and no moment about the quarter chord
    assert ta.te_flap_cl(1.0) == pytest.approx(2 * np.pi)
    assert ta.te_flap_cm_quarter(1.0) == pytest.approx(0.0, abs=1e-15)


def test_half_chord_flap_by_hand() -> None:
    # E = 0.5: theta_h = pi/2, C_L = 2 (pi/2 + 1), C_M = -(1/2) (1)(1)
    assert ta.te_flap_cl(0.5) == pytest.approx(np.pi + 2.0)
    assert ta.te_flap_cm_quarter(0.5) == pytest.approx(-0.5)


def test_leading_and_trailing_surfaces_add_up_to_the_plate() -> None:
    for e in (0.1, 0.17, 0.3):
        assert ta.le_flap_cl(e) + ta.te_flap_cl(1.0 - e) == pytest.approx(2 * np.pi)
        assert ta.le_flap_cm_quarter(e) == pytest.approx(-ta.te_flap_cm_quarter(1.0 - e))


def test_wagner_starts_at_half_and_tends_to_one() -> None:
    assert ta.wagner(0.0) == pytest.approx(0.5)
    assert ta.wagner(1e4) == pytest.approx(1.0)
    assert np.all(np.diff(ta.wagner(np.linspace(0.0, 50.0, 200))) > 0.0)
