"""Aerodynamic kernels: the planar horseshoe vortex (Eq. 8, cleaned) and the 2-D point vortex.

Convention: the kernel is the *downwash* (positive in -z) at a collocation point induced by an
element of unit circulation Gamma/(cU); positive Gamma is lift-positive (Kutta-Joukowski), so a
positive angle of attack needs a positive downwash and gives positive lift.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.floating[Any]]

_FOUR_PI = 4.0 * np.pi


def _leg_term(dx: FloatArray, dy: FloatArray) -> FloatArray:
    """(1 + r/dx)/dy with r = hypot(dx, dy), written without cancellation for dx < 0.

    For dx < 0, 1 + r/dx = (dx + r)/dx and dx + r = dy^2/(r - dx).
    """
    r = np.hypot(dx, dy)
    upstream = dx < 0.0
    safe_dx = np.where(dx == 0.0, 1.0, dx)
    downstream_term = (1.0 + r / safe_dx) / dy
    upstream_term = dy / (safe_dx * (r - dx))
    return np.where(upstream, upstream_term, downstream_term)


def horseshoe_downwash(
    x_c: ArrayLike, y_c: ArrayLike, x_v: ArrayLike, y_a: ArrayLike, y_b: ArrayLike
) -> FloatArray:
    """Downwash of a planar horseshoe vortex of unit strength (Eq. 8 with its signs fixed).

    The bound segment lies at x = x_v from y = y_a to y = y_b (y_a < y_b, vortex vector along +y),
    with trailing legs from both ends to x = +infinity. At (x_c, y_c):

        K = 1/(4 pi (y_c - y_a)) [1 + r_a/(x_c - x_v)] - 1/(4 pi (y_c - y_b)) [1 + r_b/(x_c - x_v)]

    with r_a = hypot(x_c - x_v, y_c - y_a), r_b likewise. This is the negative of Eq. 8 as printed;
    with this sign a positive Gamma gives positive lift, and the bound segment alone tends to the
    2-D value 1/(2 pi (x_c - x_v)) for an infinite span. All arguments broadcast.
    """
    dx = np.asarray(x_c, float) - np.asarray(x_v, float)
    y1 = np.asarray(y_c, float) - np.asarray(y_a, float)
    y2 = np.asarray(y_c, float) - np.asarray(y_b, float)
    return (_leg_term(dx, y1) - _leg_term(dx, y2)) / _FOUR_PI


def point_vortex_downwash(x_c: ArrayLike, x_v: ArrayLike) -> FloatArray:
    """2-D downwash of a unit point vortex at x_v on a collocation point at x_c: 1/(2 pi (x_c - x_v))."""
    return 1.0 / (2.0 * np.pi * (np.asarray(x_c, float) - np.asarray(x_v, float)))


def image_sign(images: str) -> float:
    """+1 for symmetric, -1 for antisymmetric (rolling) images, 0 for none (Eq. under 9)."""
    return {"symmetric": 1.0, "antisymmetric": -1.0, "none": 0.0}[images]


def horseshoe_with_image(
    x_c: ArrayLike,
    y_c: ArrayLike,
    x_v: ArrayLike,
    y_a: ArrayLike,
    y_b: ArrayLike,
    images: str,
) -> FloatArray:
    """Kernel of a right-wing element plus its mirror image about y = 0 (Eq. under 9).

    The mirror element spans -y_b .. -y_a. Antisymmetric images (A = K_right - K_mirror) model the
    rolling wing, whose left wing carries the mirror load with opposite sign.
    """
    k = horseshoe_downwash(x_c, y_c, x_v, y_a, y_b)
    s = image_sign(images)
    if s != 0.0:
        k = k + s * horseshoe_downwash(x_c, y_c, x_v, -np.asarray(y_b), -np.asarray(y_a))
    return k
