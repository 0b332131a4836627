"""Lattice geometry: bad input, hinge handling and effective surface chords."""

from __future__ import annotations

import pytest

from rollwing_ros.aero.lattice import ControlSurface, Lattice


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"span": 0.0, "root": 0.1}, "span"),
        ({"span": -1.0, "root": 0.1}, "span"),
        ({"span": float("nan"), "root": 0.1}, "span"),
        ({"span": 1.0, "root": -0.1}, "root"),
        ({"span": 1.0, "root": 0.1, "km": 0}, "km"),
        ({"span": 1.0, "root": 0.1, "kn": 0}, "kn"),
        ({"span": 1.0, "root": 0.1, "n_wake": 0}, "n_wake"),
        ({"span": 1.0, "root": 0.1, "relaxation": 1.0}, "relaxation"),
        ({"span": 1.0, "root": 0.1, "images": "mirror"}, "images"),
    ],
)
def test_bad_geometry_raises_clear_error(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        Lattice.wing(**kwargs)


@pytest.mark.parametrize("chord", [0.0, 1.0, 1.2, -0.1, float("nan")])
def test_hinge_outside_chord_raises(chord: float) -> None:
    with pytest.raises(ValueError, match="hinge outside the chord"):
        ControlSurface(chord)


def test_bad_surface_span_raises() -> None:
    with pytest.raises(ValueError, match="span"):
        ControlSurface(0.2, 0.6, 0.4)


def test_hinge_between_element_edges_is_explicit() -> None:
    s = ControlSurface(0.17)
    overlap = Lattice.airfoil(km=40, te=s, le=s, hinge_rule="overlap")
    colloc = Lattice.airfoil(km=40, te=s, le=s, hinge_rule="collocation")
    # 17 % of the chord is 6.8 elements of 2.5 %.
    assert overlap.effective_chord(s, leading=False) == pytest.approx(0.17, abs=1e-12)
    assert overlap.effective_chord(s, leading=True) == pytest.approx(0.17, abs=1e-12)
    # TE: collocation points at 0.84375 and aft lie on the surface -> 7 elements (0.175).
    assert colloc.effective_chord(s, leading=False) == pytest.approx(0.175, abs=1e-12)
    # LE: collocation points up to 0.16875 -> 7 elements too.
    assert colloc.effective_chord(s, leading=True) == pytest.approx(0.175, abs=1e-12)
    w = overlap.surface_weights(s, leading=False)[0]
    assert w[33] == pytest.approx(0.8)
    assert w[32] == 0.0
    assert w[34] == pytest.approx(1.0)


def test_spanwise_extent_weights_partial_strips() -> None:
    s = ControlSurface(0.2, 0.55, 1.0)
    lat = Lattice.wing(span=1.0, root=0.0, km=10, kn=10, te=s)
    w = lat.surface_weights(s, leading=False)
    assert w[4].max() == 0.0
    assert w[5].max() == pytest.approx(0.5)
    assert w[9].max() == pytest.approx(1.0)
