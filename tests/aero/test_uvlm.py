"""The discrete-time vortex lattice (Eqs. 9-11): limits, steady vs marching, linearity, signs."""

from __future__ import annotations

import numpy as np
import pytest

from rollwing_ros.aero import loads
from rollwing_ros.aero import thin_airfoil as ta
from rollwing_ros.aero.lattice import ControlSurface, Lattice
from rollwing_ros.aero.uvlm import VortexLattice


def total_cl(model: VortexLattice, g_new: np.ndarray, g_old: np.ndarray | None = None) -> float:
    lat = model.lattice
    return loads.total_lift_coefficient(
        lat, loads.local_lift_coefficient(lat, loads.pressure(lat, g_new, g_old))
    )


def test_table1_lift_within_1_percent_of_paper(airfoil_model: VortexLattice) -> None:
    """Paper Table 1 'present method': 6.271, 3.398, 0.266."""
    m = airfoil_model
    for kw, paper in (({"alpha": 1.0}, 6.271), ({"eta_te": 1.0}, 3.398), ({"eta_le": 1.0}, 0.266)):
        assert total_cl(m, m.steady(m.downwash(**kw))) == pytest.approx(paper, rel=0.01)


def test_airfoil_lift_slope_is_two_pi_and_flaps_converge_to_glauert() -> None:
    s = ControlSurface(0.2)
    m = VortexLattice.assemble(Lattice.airfoil(km=160, n_wake=1, te=s, le=s))
    assert total_cl(m, m.steady(m.downwash(alpha=1.0))) == pytest.approx(2 * np.pi, rel=1e-9)
    # Lumped vortices converge to thin-airfoil theory as km grows (0.4 % at km = 160).
    assert total_cl(m, m.steady(m.downwash(eta_te=1.0))) == pytest.approx(
        ta.te_flap_cl(0.2), rel=0.005
    )


def test_very_long_wing_tends_to_two_pi() -> None:
    """2-D limit: midspan local lift of a wing of span 200 c (symmetric images) -> 2 pi."""
    lat = Lattice.wing(span=100.0, root=0.0, km=4, kn=400, n_wake=1, images="symmetric")
    m = VortexLattice.assemble(lat)
    cl = loads.local_lift_coefficient(lat, loads.pressure(lat, m.steady(m.downwash(alpha=1.0))))
    assert cl[0] == pytest.approx(2 * np.pi, rel=0.01)
    assert cl[0] < 2 * np.pi


def test_time_marching_reaches_direct_steady_solution(wing_model: VortexLattice) -> None:
    m = wing_model
    rhs = m.downwash(alpha=0.3, eta_te=1.0, eta_le=-0.5)
    g = m.marcher().step_response(rhs, 2500)
    steady = m.steady(rhs)
    assert np.max(np.abs(g[-1] - steady)) <= 1e-6 * np.max(np.abs(steady))


def test_marcher_equals_full_eq9(wing_model: VortexLattice) -> None:
    """The wake-eliminated stepper is Eq. 9 itself: A G^{t+1} = T w - B G^t."""
    m = wing_model
    a, b, t = m.system_matrices()
    w = np.array([0.2, 0.1, 1.0, 0.4])
    gg = np.zeros(a.shape[0])
    g, h = np.zeros(m.lattice.n_wing), np.zeros(a.shape[0] - m.lattice.n_wing)
    marcher = m.marcher()
    for _ in range(30):
        gg = np.linalg.solve(a, t @ w - b @ gg)
        g, h = marcher.step(g, h, m.transfer @ w)
    assert np.allclose(gg, np.concatenate([g, h]), rtol=0, atol=1e-12)


def test_full_steady_system_has_no_wake(wing_model: VortexLattice) -> None:
    m = wing_model
    a, b, t = m.system_matrices()
    w = np.array([1.0, 0.0, 0.5, 0.0])
    full = np.linalg.solve(a + b, t @ w)
    nw = m.lattice.n_wing
    assert np.allclose(full[nw:], 0.0, atol=1e-12)
    assert np.allclose(full[:nw], m.steady(m.transfer @ w), rtol=1e-10)


def test_linearity_and_superposition(wing_model: VortexLattice) -> None:
    m = wing_model
    marcher = m.marcher()
    inputs = [{"alpha": 1.0}, {"roll_rate": 1.0}, {"eta_te": 1.0}, {"eta_le": 1.0}]
    coef = [0.3, -0.7, 1.1, 2.0]
    parts = [marcher.step_response(m.downwash(**kw), 60) for kw in inputs]
    combined = marcher.step_response(
        m.downwash(alpha=0.3, roll_rate=-0.7, eta_te=1.1, eta_le=2.0), 60
    )
    assert np.allclose(combined, sum(c * p for c, p in zip(coef, parts, strict=True)), atol=1e-12)


@pytest.mark.parametrize("name", ["alpha", "eta_te", "eta_le"])
def test_each_positive_input_gives_positive_lift(wing_model: VortexLattice, name: str) -> None:
    """alpha nose up, eta_te trailing edge down, eta_le leading edge up: all lift-positive."""
    m = wing_model
    assert total_cl(m, m.steady(m.downwash(**{name: 1.0}))) > 0.0


def test_positive_roll_rate_reduces_lift_on_rising_wing(wing_model: VortexLattice) -> None:
    m = wing_model
    assert total_cl(m, m.steady(m.downwash(roll_rate=1.0))) < 0.0
