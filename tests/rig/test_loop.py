"""The rig's compiled time loop (rig/loop.py): rolling dynamics with stick/slip and the samples."""

from __future__ import annotations

import numpy as np
import pytest

from rollwing_ros.aeroelastic.rom import ReducedOrderStepper
from rollwing_ros.aeroelastic.stepping import FullOrderStepper
from rollwing_ros.rig import loop


def test_roll_step_sticks_and_never_chatters() -> None:
    # Breakaway 1.0, sliding 0.5: a moment of 0.9 holds, 1.1 breaks away.
    assert loop.roll_step(0.0, True, 0.9, -0.1, 1.0, 0.01, 1.0, 0.5) == (0.0, True, 0.9)
    p, stuck, f = loop.roll_step(0.0, True, 1.1, -0.1, 1.0, 0.01, 1.0, 0.5)
    assert p > 0.0 and not stuck and f == 0.5
    # A rolling wing whose drive drops below sliding decelerates and stops exactly at zero.
    p, stuck = 1.0, False
    history = []
    for _ in range(5000):
        p, stuck, _ = loop.roll_step(p, stuck, 0.2, -0.1, 1.0, 0.01, 1.0, 0.5)
        history.append(p)
    assert p == 0.0 and stuck
    assert min(history) >= 0.0  # never through zero
    assert np.count_nonzero(np.diff(np.sign(history))) == 1


def _coasting_rig(p0: float, sliding: float) -> tuple[np.ndarray, np.ndarray]:
    """Loop state and parameters of a wing rolling at p0 with the tunnel off (no aerodynamics),
    unit roll inertia, friction ``sliding`` (breakaway the same), steps of 1 ms."""
    st = np.zeros(loop.N_STATE)
    st[loop.P] = p0
    par = np.zeros(loop.N_PAR)
    par[loop.K_ALPHA] = 1.0
    par[loop.I_ROLL] = 1.0
    par[loop.M_BREAK] = par[loop.M_SLIDE] = sliding
    par[loop.TUN_RATE], par[loop.TUN_MAX] = 1.0, 40.0
    par[loop.U_MIN] = 0.5
    par[loop.DT_MAX] = 1e-3
    return st, par


def _run(st: np.ndarray, par: np.ndarray, t_stop: float, period: float) -> tuple:
    out_t, out_phi = np.zeros(10000), np.zeros(10000)
    n, next_sample = loop.run_until(
        st,
        par,
        loop.FULL_ORDER,
        FullOrderStepper.placeholder_kernel_arrays(),
        ReducedOrderStepper.placeholder_kernel_arrays(),
        t_stop,
        period,
        period,
        out_t,
        out_phi,
    )
    return out_t[:n], out_phi[:n], next_sample


def test_samples_interpolate_the_roll_angle_between_steps() -> None:
    """Without friction the wing keeps its rate: the roll angle at each sample instant (2.5 ms
    apart, not on the 1 ms steps) is p t, and the samples stop at the last step's end."""
    st, par = _coasting_rig(2.0, 0.0)
    t, phi, next_sample = _run(st, par, 1.0, 2.5e-3)
    assert t.shape[0] == 400
    assert t == pytest.approx(np.arange(1, 401) * 2.5e-3, abs=1e-12)
    assert phi == pytest.approx(2.0 * t, abs=1e-12)
    assert next_sample == pytest.approx(401 * 2.5e-3, abs=1e-12)
    assert st[loop.T] == pytest.approx(1.0, abs=1e-9) and st[loop.STUCK] == 0.0


def test_sliding_friction_stops_the_wing_after_p0_squared_over_2a() -> None:
    """A constant deceleration a = M_f / I from p0 stops the wing at t = p0 / a, after rolling
    p0^2 / (2 a) (the trapezoidal angle is exact for a rate linear in time), and it stays."""
    st, par = _coasting_rig(1.0, 0.5)
    _run(st, par, 3.0, 1e-3)
    assert st[loop.P] == 0.0 and st[loop.STUCK] == 1.0
    assert st[loop.PHI] == pytest.approx(1.0**2 / (2 * 0.5), rel=1e-9)
    assert st[loop.M_FRIC] == 0.0  # at rest with no drive: friction carries nothing


def _stribeck_roots(b: float, a: float, law: tuple[float, float, float, float]) -> list[float]:
    """Every s > 0 with a s + F(s) = b (F the Stribeck law), by a fine scan and brentq: the
    reference for the kernel's bracketing."""
    from scipy.optimize import brentq

    m_b, m_s, p_s, c_v = law

    def g(s: float) -> float:
        return a * s + m_s + (m_b - m_s) * np.exp(-((s / p_s) ** 2)) + c_v * s - b

    grid = np.linspace(1e-12, 20.0, 200001)
    vals = np.array([g(s) for s in grid])
    cross = np.nonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))[0]
    return [float(brentq(g, grid[i], grid[i + 1], xtol=1e-15, rtol=9e-16)) for i in cross]


def test_roll_step_with_a_steep_stribeck_drop_takes_the_root_nearest_the_previous_rate() -> None:
    """I/dt - m1 = 0.1 against a drop of 0.5 over p_S = 1 rad/s: a (p' - p) = m0 + m1 p' - M_f(p')
    is not monotone in p' (three roots for a drive of 1.001 N m). From rest the wing takes the
    smallest, rolling it stays on the branch nearest its rate; each is the equation's root to
    the last bits. With no root ahead the wing stops and the stick rule holds it."""
    inertia, dt, m1 = 5e-4, 0.01, -0.05
    a = inertia / dt
    law = (1.0, 0.5, 1.0, 0.0)  # M_b, M_s, p_S, c_v

    def step(p: float, stuck: bool, drive: float) -> tuple[float, bool, float]:
        m0 = drive - a * p  # so that d (a p + m0) = drive for p >= 0
        return loop.roll_step(p, stuck, m0, m1, inertia, dt, *law)

    roots = _stribeck_roots(1.001, a - m1, law)
    assert len(roots) == 3 and roots[0] < 0.1 < roots[1] < 1.0 < 4.0 < roots[2]
    for p, stuck, want in ((0.0, True, roots[0]), (0.8, False, roots[1]), (5.0, False, roots[2])):
        p_new, stuck_new, f = step(p, stuck, 1.001)
        assert not stuck_new and p_new == pytest.approx(want, rel=1e-13)
        assert f == loop.friction_law(p_new, *law)
        m0 = 1.001 - a * p
        assert a * (p_new - p) - (m0 + m1 * p_new - f) == pytest.approx(0.0, abs=1e-15)
    # a drive of 0.9: g(0) > 0, two roots ahead; rolling at 3 rad/s the wing keeps the upper one
    pair = _stribeck_roots(0.9, a - m1, law)
    assert len(pair) == 2
    assert step(3.0, False, 0.9)[0] == pytest.approx(pair[1], rel=1e-13)
    # a drive of 0.6: no root (a s + F(s) > 0.6 for every s > 0): stops, and 0.6 - a p holds
    assert _stribeck_roots(0.6, a - m1, law) == []
    p_new, stuck_new, f = step(0.5, False, 0.6)
    assert (p_new, stuck_new, f) == (0.0, True, 0.6 - a * 0.5)


def test_roll_step_solves_the_monotone_stribeck_and_the_viscous_step_exactly() -> None:
    """At the rig's scale (I/dt 7 N m s/rad, drops of mN m) the step is monotone: the kernel's
    root is the reference's to 1e-15; with p_S = 0 and c_v > 0 the closed form satisfies the
    implicit equation with M_f = M_s + c_v p' (and with both 0 the defaults are the dry law)."""
    inertia, dt, m0, m1 = 1.2e-3, 1.7e-4, 0.0105, -1.3e-3
    a = inertia / dt
    law = (6.2e-3, 1.9e-3, 4.0, 2e-4)
    p = 5.0
    p_new, stuck, f = loop.roll_step(p, False, m0, m1, inertia, dt, *law)
    (want,) = _stribeck_roots(a * p + m0, a - m1, law)
    assert not stuck and p_new == pytest.approx(want, rel=1e-15)
    assert f == loop.friction_law(p_new, *law)
    p_new, stuck, f = loop.roll_step(p, False, m0, m1, inertia, dt, 6.2e-3, 1.9e-3, 0.0, 2e-4)
    assert f == pytest.approx(1.9e-3 + 2e-4 * p_new, rel=1e-15)
    assert a * (p_new - p) == pytest.approx(m0 + m1 * p_new - f, rel=1e-13)
    # rolling backwards: the friction opposes the rate
    p_new, _, f = loop.roll_step(-p, False, -m0, m1, inertia, dt, *law)
    assert p_new == pytest.approx(-want, rel=1e-15) and f < 0.0
    assert loop.roll_step(p, False, m0, m1, inertia, dt, 6.2e-3, 1.9e-3) == loop.roll_step(
        p, False, m0, m1, inertia, dt, 6.2e-3, 1.9e-3, 0.0, 0.0
    )
