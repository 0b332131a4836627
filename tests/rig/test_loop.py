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
