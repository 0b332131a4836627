"""The horseshoe kernel (Eq. 8, cleaned) against a direct Biot-Savart sum of its three segments."""

from __future__ import annotations

import numpy as np
import pytest

from rollwing_ros.aero.kernel import horseshoe_downwash, horseshoe_with_image, point_vortex_downwash


def segment_velocity(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Biot-Savart velocity at p of a unit straight vortex segment a -> b (Katz & Plotkin 10.115)."""
    r1, r2 = p - a, p - b
    r0 = b - a
    cross = np.cross(r1, r2)
    c2 = cross @ cross
    k = r0 @ (r1 / np.linalg.norm(r1) - r2 / np.linalg.norm(r2)) / (4 * np.pi * c2)
    return k * cross


def biot_savart_horseshoe(
    p: np.ndarray, xv: float, ya: float, yb: float, far: float = 1e7
) -> float:
    """Downwash (-w_z) of legs from x = far to (xv, ya), bound to (xv, yb), back out to x = far."""
    pts = [
        np.array([far, ya, 0.0]),
        np.array([xv, ya, 0.0]),
        np.array([xv, yb, 0.0]),
        np.array([far, yb, 0.0]),
    ]
    v = sum(segment_velocity(p, pts[i], pts[i + 1]) for i in range(3))
    return -float(v[2])


@pytest.mark.parametrize(
    "xc,yc",
    [(0.3, 0.05), (-0.2, 0.05), (0.01, 0.3), (-0.01, -0.4), (2.0, 1.7), (0.7, -0.049), (-3.0, 0.0)],
)
def test_kernel_equals_biot_savart(xc: float, yc: float) -> None:
    xv, ya, yb = 0.0, -0.05, 0.1
    expected = biot_savart_horseshoe(np.array([xc, yc, 0.0]), xv, ya, yb)
    got = float(horseshoe_downwash(xc, yc, xv, ya, yb))
    # The reference truncates the legs at 1e7 chords: error of order 1e-7 relative at most.
    assert got == pytest.approx(expected, rel=1e-6, abs=1e-12)


def test_positive_circulation_gives_downwash_behind_and_upwash_ahead() -> None:
    assert horseshoe_downwash(0.5, 0.0, 0.0, -0.5, 0.5) > 0.0
    assert horseshoe_downwash(-0.5, 0.0, 0.0, -0.5, 0.5) < 0.0


def test_bound_segment_tends_to_2d_point_vortex_for_infinite_span() -> None:
    # A long bound segment seen from close by: the legs are far, the bound vortex dominates.
    k3 = float(horseshoe_downwash(0.1, 0.0, 0.0, -1e7, 1e7))
    assert k3 == pytest.approx(float(point_vortex_downwash(0.1, 0.0)), rel=1e-6)


def test_antisymmetric_image_is_difference() -> None:
    k = horseshoe_with_image(0.4, 0.3, 0.0, 0.2, 0.4, "antisymmetric")
    direct = horseshoe_downwash(0.4, 0.3, 0.0, 0.2, 0.4) - horseshoe_downwash(
        0.4, 0.3, 0.0, -0.4, -0.2
    )
    assert float(k) == pytest.approx(float(direct), rel=1e-14)
