"""The compiled inner loops of the steppers (aeroelastic/kernels.py) against the matrix formulas
their docstrings state, on random operands."""

from __future__ import annotations

import numpy as np
import pytest

from rollwing_ros.aeroelastic.kernels import (
    as_float_arrays,
    fo_commit,
    fo_predict,
    lti_commit,
    lti_predict,
)


@pytest.fixture()
def rng() -> np.random.Generator:
    return np.random.default_rng(7)


def test_dense_lti_predict_and_commit(rng) -> None:
    """moments = M_x x + M_u theta' at alpha' = p' = 0, and x' = F x + F_u theta'."""
    n = 9
    x, m_x, m_u = rng.standard_normal(n), rng.standard_normal((2, n)), rng.standard_normal((2, 4))
    f, f_u, theta = rng.standard_normal((n, n)), rng.standard_normal((n, 4)), rng.standard_normal(4)
    torsion, roll = lti_predict(x, m_x, m_u, theta[2], theta[3])
    expected = m_x @ x + m_u @ np.array([0.0, 0.0, theta[2], theta[3]])
    assert (torsion, roll) == pytest.approx(tuple(expected), rel=1e-12)
    new = f @ x + f_u @ theta
    lti_commit(x, f, f_u, theta, np.zeros(n))
    assert x == pytest.approx(new, rel=1e-12)


def test_full_order_predict_and_commit(rng) -> None:
    """y0 = P_state s + P_te eta_te + P_le eta_le, moments y0[:2] + s[-2:]; the commit shifts each
    strip's wake by one element (index map src), relaxes the last, sheds the new strip sums and
    stores the new D1.g and C1.g: here a lattice of kn = 2 strips with 3 wake elements each."""
    kn, n_wake = 2, 3
    nk = kn * n_wake
    m = nk + kn + 2
    s = rng.standard_normal(m)
    p_state, p_te, p_le = rng.standard_normal((4 + kn, m)), *rng.standard_normal((2, 4 + kn))
    p_alpha, p_p = rng.standard_normal((2, 4 + kn))
    idx = np.arange(nk).reshape(kn, n_wake)
    src = np.empty((kn, n_wake), dtype=np.intp)
    src[:, 1:], src[:, 0] = idx[:, :-1], nk + np.arange(kn)
    src, last, first = src.ravel(), idx[:, -1].copy(), idx[:, 0].copy()
    eta_te, eta_le, alpha, p_bar, relax = 0.1, -0.2, 0.03, -0.01, 0.9
    y0 = np.zeros(4 + kn)
    torsion, roll = fo_predict(s, p_state, p_te, p_le, eta_te, eta_le, y0)
    y_expected = p_state @ s + p_te * eta_te + p_le * eta_le
    assert y0 == pytest.approx(y_expected, rel=1e-12)
    assert (torsion, roll) == pytest.approx((y0[0] + s[-2], y0[1] + s[-1]), rel=1e-12)
    y = y0 + p_alpha * alpha + p_p * p_bar  # the new projections
    wake = s[:nk].reshape(kn, n_wake)
    new_wake = np.empty_like(wake)
    new_wake[:, 1:] = wake[:, :-1]
    new_wake[:, -1] += relax * wake[:, -1]
    new_wake[:, 0] = s[nk : nk + kn] - y[4:]  # last step's strip sums, less the new ones
    expected = np.concatenate([new_wake.ravel(), y[4:], y[2:4]])
    fo_commit(s, y0, p_alpha, p_p, alpha, p_bar, src, last, first, relax, np.zeros(nk))
    assert s == pytest.approx(expected, rel=1e-12)


def test_as_float_arrays_makes_contiguous_float64_copies() -> None:
    a = np.arange(12, dtype=np.int32).reshape(3, 4).T
    (b,) = as_float_arrays(a)
    assert b.dtype == np.float64 and b.flags.c_contiguous and np.array_equal(a, b)


def test_the_modal_step_is_the_dense_step_of_the_roms_own_f(rng) -> None:
    """modal_commit with the ROM's eigenvalues and F_u gives x' = F x + F_u theta' of its dense F
    (the same step in O(n)), for any state and input."""
    from rollwing_ros.aeroelastic.config import load_config
    from rollwing_ros.aeroelastic.kernels import modal_commit
    from rollwing_ros.aeroelastic.rom import ReducedOrderStepper
    from rollwing_ros.aeroelastic.steady import SteadyAeroelastic

    cfg = load_config("experimental_rig")
    steady = SteadyAeroelastic(cfg.build_lattice(), cfg.elastic_axis)
    rom = ReducedOrderStepper(steady.aero, cfg.elastic_axis, 32)
    x_arr, _m_x, _m_u, z, f_u, _theta, buf = rom.kernel_arrays()
    f = rom._f
    for _ in range(20):
        x = rng.standard_normal(x_arr.shape[0])
        theta = rng.standard_normal(4)
        dense = f @ x + f_u @ theta
        modal_commit(x, z, f_u, theta, buf)
        np.testing.assert_allclose(x, dense, rtol=1e-13, atol=1e-13 * np.max(np.abs(dense)))
