"""The roll inertia of the rotating model from its geometry and materials (rig/inertia.py)."""

from __future__ import annotations

import math

import pytest

from rollwing_ros.rig.inertia import ALUMINIUM, InertiaModel


def test_inertia_derivation_by_hand() -> None:
    m = InertiaModel(0.1016, 0.1016, 0.0127)
    # Brass leading edge 1.73 x 10.16 x 0.317 cm, the rest aluminium.
    wing = 0.00317 * 0.1016 * (0.0173 * 8500 + (0.1016 - 0.0173) * 2700)
    assert m.wing_mass() == pytest.approx(wing, rel=1e-12)
    assert m.roll_inertia() == pytest.approx(1.2e-3, rel=0.05)


def test_inertia_is_the_integral_over_the_wings_plus_the_front_body() -> None:
    """A uniform strip of mass m from r_f to r_f + l has I = m ((r_f + l)^3 - r_f^3) / (3 l) (the
    integral of r^2 dm), plus m t^2/12 for the plate's thickness; the front body is a solid
    aluminium cylinder, I = M r_f^2 / 2, a small share (the module says "nearly all of it from
    the two wings")."""
    rf, ll, t, length = 0.0127, 0.1016, 0.00317, 0.15
    m = InertiaModel(0.1016, ll, rf, front_body_length=length)
    mw = m.wing_mass()
    wings = 2.0 * (mw * ((rf + ll) ** 3 - rf**3) / (3.0 * ll) + mw * t**2 / 12.0)
    body = 0.5 * ALUMINIUM * math.pi * rf**2 * length * rf**2
    assert m.roll_inertia() == pytest.approx(wings + body, rel=1e-12)
    assert body / m.roll_inertia() < 0.02
    no_body = InertiaModel(0.1016, ll, rf, front_body_length=0.0).roll_inertia()
    assert m.roll_inertia() - no_body == pytest.approx(body, rel=1e-9)
