"""Exact references for the 2-D validation: thin-airfoil theory (Glauert) and Wagner's function."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def _hinge_angle(x_hinge: float) -> float:
    """Glauert angle theta_h of a hinge at x_hinge/c, with x = (1 - cos theta)/2."""
    return float(np.arccos(1.0 - 2.0 * x_hinge))


def te_flap_cl(chord_fraction: float) -> float:
    """dC_L/d eta of a trailing-edge flap of chord fraction E: 2 (pi - theta_h + sin theta_h)."""
    th = _hinge_angle(1.0 - chord_fraction)
    return 2.0 * (np.pi - th + np.sin(th))


def te_flap_cm_quarter(chord_fraction: float) -> float:
    """dC_M,c/4/d eta of a trailing-edge flap (nose up positive): -(1/2) sin theta_h (1 - cos theta_h)."""
    th = _hinge_angle(1.0 - chord_fraction)
    return -0.5 * np.sin(th) * (1.0 - np.cos(th))


def le_flap_cl(chord_fraction: float) -> float:
    """dC_L/d eta of a leading-edge surface (leading edge up positive).

    Rotating the nose up about a hinge at E is the whole plate at incidence eta plus the aft
    (1 - E) deflected trailing edge up: 2 pi - te_flap_cl(1 - E).
    """
    return 2.0 * np.pi - te_flap_cl(1.0 - chord_fraction)


def le_flap_cm_quarter(chord_fraction: float) -> float:
    """dC_M,c/4/d eta of a leading-edge surface: 0 - te_flap_cm_quarter(1 - E)."""
    return -te_flap_cm_quarter(1.0 - chord_fraction)


def wagner(s: ArrayLike) -> NDArray[np.float64]:
    """Wagner's function phi(s), R. T. Jones' approximation, s in semichords travelled (s = 2 tau)."""
    s = np.asarray(s, float)
    return 1.0 - 0.165 * np.exp(-0.0455 * s) - 0.335 * np.exp(-0.3 * s)
