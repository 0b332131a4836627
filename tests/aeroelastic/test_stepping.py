"""Time marching (aeroelastic/stepping.py, Eq. 16): the full-order stepper against the direct
steady solution, the paper's zero-inertia step with the stick rule, the predict/commit guard."""

from __future__ import annotations

import numpy as np
import pytest

from rollwing_ros.aero import loads
from rollwing_ros.aeroelastic.stepping import (
    AeroStepper,
    AffineMoments,
    FullOrderStepper,
    march_to_steady,
    solve_zero_inertia,
)


@pytest.mark.parametrize("u", [9.0, 15.0, 24.0])
@pytest.mark.parametrize("friction", [False, True])
def test_time_marching_equals_direct_steady(rig, u: float, friction: bool) -> None:
    cfg, model = rig
    lam = cfg.lam(u)
    fr = cfg.friction_moment / cfg.dynamic_pressure_scale(u) if friction else 0.0
    direct = model.solve(lam, cfg.eta_te, 0.0, fr)
    marched, _ = march_to_steady(
        FullOrderStepper(model.aero, cfg.elastic_axis), 1 / lam, cfg.eta_te, 0.0, fr
    )
    assert marched.stuck == bool(direct.stuck[0])
    assert marched.p_bar == pytest.approx(direct.p_bar[0], abs=1e-8)
    assert marched.alpha == pytest.approx(direct.alpha[0], abs=1e-8)


def test_zero_inertia_step_sticks_below_friction_and_solves_eq16_above() -> None:
    """Stuck while |R(alpha0, 0)| <= the friction (alpha0 from the torsion row alone); rolling,
    the torsion and roll rows [[K + t_alpha, t_p], [r_alpha, r_p]] [alpha, p] = [-t0, f - r0]
    solved independently here, or p = (f - r0) / r_p with the spring locked."""
    m = AffineMoments(t0=0.1, t_alpha=-0.5, t_p=0.2, r0=0.3, r_alpha=0.4, r_p=-1.0)
    k_bar = 2.0
    alpha0 = -0.1 / (2.0 - 0.5)
    held = solve_zero_inertia(m, k_bar, 0.3, False)
    assert held.stuck and held.p_bar == 0.0 and held.alpha == pytest.approx(alpha0, rel=1e-15)
    assert held.roll_moment == pytest.approx(0.3 + 0.4 * alpha0, rel=1e-15)
    f = 0.1
    rolling = solve_zero_inertia(m, k_bar, f, False)
    alpha, p = np.linalg.solve([[k_bar - 0.5, 0.2], [0.4, -1.0]], [-0.1, f - 0.3])
    assert not rolling.stuck and rolling.roll_moment == f
    assert (rolling.alpha, rolling.p_bar) == pytest.approx((alpha, p), rel=1e-12)
    locked = solve_zero_inertia(m, k_bar, f, True)
    assert (locked.alpha, locked.p_bar) == (0.0, pytest.approx((f - 0.3) / -1.0, rel=1e-15))


def test_commit_needs_a_predict_first(rig) -> None:
    cfg, model = rig
    st = FullOrderStepper(model.aero, cfg.elastic_axis)
    with pytest.raises(RuntimeError, match="predict"):
        st.commit(0.0, 0.0)
    st.predict(cfg.eta_te, 0.0)
    st.commit(0.0, 0.0)
    with pytest.raises(RuntimeError, match="predict"):
        st.commit(0.0, 0.0)  # one commit per predict
    st.predict(cfg.eta_te, 0.0)
    st.reset()
    with pytest.raises(RuntimeError, match="predict"):
        st.commit(0.0, 0.0)  # a reset forgets the prediction
    assert isinstance(st, AeroStepper)


def test_full_order_stepper_is_eq16_marched_with_the_whole_wake(rig) -> None:
    """The stepper keeps only projections of Gamma; the Marcher (rollwing_ros.aero.uvlm) keeps
    all of it. For a random history of theta = (alpha, p_bar, eta_te, eta_le) the moments the
    stepper predicts, evaluated at the committed alpha and p_bar, are the full Eq. 16's
    D2.g^{t+1} + D1.g^t and C2.g^{t+1} + C1.g^t. rescale multiplies the state."""
    cfg, model = rig
    aero, lat = model.aero, model.lattice
    st = FullOrderStepper(aero, cfg.elastic_axis)
    marcher = aero.marcher()
    d2, d1 = loads.moment_vectors(lat, cfg.elastic_axis)
    c2, c1 = loads.roll_vectors(lat)
    g, h = np.zeros(lat.n_wing), np.zeros(lat.kn * lat.n_wake)
    theta = np.random.default_rng(0).uniform(-0.05, 0.05, (60, 4))
    for alpha, p_bar, te, le in theta:
        m = st.predict(te, le)
        st.commit(alpha, p_bar)
        g_new, h = marcher.step(g, h, aero.transfer @ np.array([alpha, p_bar, te, le]))
        torsion, roll = d2 @ g_new + d1 @ g, c2 @ g_new + c1 @ g
        g = g_new
        assert m.t0 + m.t_alpha * alpha + m.t_p * p_bar == pytest.approx(torsion, rel=1e-9)
        assert m.r0 + m.r_alpha * alpha + m.r_p * p_bar == pytest.approx(roll, rel=1e-9)
    before = st.s.copy()
    st.rescale(0.5)
    assert np.array_equal(st.s, 0.5 * before)
