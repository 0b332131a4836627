"""Reversal and divergence margins under an estimate (rollwing_ros.shadow_live.margins): at the
configuration's values the speeds are the existing steady model's for the experimental rig,
stiffness +20 % raises both by sqrt(1.2) (lambda fixed), the margins' signs, the stiffness's
interval carried through, nothing for a rigid wing, and cheap enough for once a second."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from rollwing_ros.aeroelastic.roll_curves import RigCurves
from rollwing_ros.aeroelastic.steady import SteadyAeroelastic
from rollwing_ros.interfaces.rig_description import RigDescription
from rollwing_ros.ros.jobs.calibrate_job import CalibrationStart, starting_configuration
from rollwing_ros.shadow_live.margins import MarginModel

K = "torsional_stiffness"
GEARINGS = (-1.0, 0.0, 1.0)


@pytest.fixture(scope="module")
def start() -> CalibrationStart:
    return starting_configuration("experimental_rig")


@pytest.fixture(scope="module")
def existing(start) -> tuple[dict[float, float], float]:
    """What the existing code reports for the rig: RigCurves' reversal speed at each gearing,
    and the held wing's divergence speed as the rig takes it (rollwing_ros.rig.rig.Rig)."""
    cfg = start.cfg
    steady = SteadyAeroelastic(cfg.build_lattice(), cfg.elastic_axis)
    curves = RigCurves(cfg, steady)
    return {r: curves.reversal_speed(r) for r in GEARINGS}, cfg.airspeed_at(
        steady.divergence_lambda(rolling=False)
    )


def test_nominal_speeds_are_the_existing_ones(start, existing) -> None:
    reversal, divergence = existing
    uncapped = MarginModel(start.model)
    eta = start.cfg.eta_te
    for r in GEARINGS:
        u_r, u_d = uncapped.speeds(start.start, eta, r * eta)
        assert u_r == pytest.approx(reversal[r], rel=1e-9), r
        assert u_d == pytest.approx(divergence, rel=1e-9)
    # the tunnel's top speed (40 m/s) caps them: the rig's divergence (about 62 m/s) is beyond it
    capped = MarginModel.of(start)
    assert capped.top_speed == start.twin.tunnel.max_speed == 40.0
    m = capped.margins(start.start, 20.0, eta, 0.0)
    assert m.reversal_speed == pytest.approx(reversal[0.0], rel=1e-9)
    assert divergence > 40.0 and m.divergence_speed is None and m.divergence_margin is None
    # ... or a recorded one
    d = RigDescription("experimental_rig", 0, 0.0, 20.0, {"tunnel.max_speed": 70.0})
    assert MarginModel.of(start, d).margins(start.start, 20.0, eta, 0.0).divergence_speed == (
        pytest.approx(divergence, rel=1e-9)
    )


def test_stiffness_up_20_percent_raises_both_by_sqrt_1_2(start) -> None:
    mm = MarginModel(start.model)
    eta = start.cfg.eta_te
    stiffer = dict(start.start) | {K: 1.2 * start.start[K]}
    for r in GEARINGS:
        a, b = mm.speeds(start.start, eta, r * eta), mm.speeds(stiffer, eta, r * eta)
        assert b[0] / a[0] == pytest.approx(math.sqrt(1.2), rel=1e-9)
        assert b[1] / a[1] == pytest.approx(math.sqrt(1.2), rel=1e-9)


def test_margins_have_the_right_sign(start, existing) -> None:
    mm = MarginModel(start.model)
    eta = start.cfg.eta_te
    u_r, u_d = existing[0][0.0], existing[1]
    below = mm.margins(start.start, u_r - 3.0, eta, 0.0)
    assert below.reversal_margin == pytest.approx(3.0) and below.divergence_margin > 0.0
    past = mm.margins(start.start, u_r + 2.0, eta, 0.0)
    assert past.reversal_margin == pytest.approx(-2.0)
    assert past.divergence_margin == pytest.approx(u_d - u_r - 2.0)
    assert mm.margins(start.start, u_d + 1.0, eta, 0.0).divergence_margin == pytest.approx(-1.0)


def test_intervals_are_the_stiffness_ends(start) -> None:
    mm = MarginModel(start.model)
    eta = start.cfg.eta_te
    th = dict(start.start)
    ci = {K: 0.05 * th[K]}
    m = mm.margins(th, 20.0, eta, 0.0, ci95=ci)
    lo = mm.speeds(th | {K: th[K] - ci[K]}, eta, 0.0)
    hi = mm.speeds(th | {K: th[K] + ci[K]}, eta, 0.0)
    assert m.reversal_interval == pytest.approx((lo[0], hi[0]))
    assert m.divergence_interval == pytest.approx((lo[1], hi[1]))
    assert m.reversal_interval[0] < m.reversal_speed < m.reversal_interval[1]
    # at r = 0 the trailing edge's factor does not move the reversal; at r = 1 it does
    ci |= {"effectiveness.trailing_edge": 0.1}
    assert mm.margins(th, 20.0, eta, 0.0, ci95=ci).reversal_interval == pytest.approx(
        m.reversal_interval
    )
    one = mm.margins(th, 20.0, eta, eta, ci95=ci)
    only_k = mm.margins(th, 20.0, eta, eta, ci95={K: ci[K]})
    assert one.reversal_interval[0] < only_k.reversal_interval[0]
    assert one.reversal_interval[1] > only_k.reversal_interval[1]
    assert mm.margins(th, 20.0, eta, 0.0).reversal_interval is None  # no ci95, no interval


def test_a_rigid_wing_neither_reverses_nor_diverges(start) -> None:
    mm = MarginModel(start.model)
    eta = start.cfg.eta_te
    m = mm.margins(start.start, 20.0, eta, 0.0, spring_locked=True, ci95={K: 0.01})
    assert m.spring_locked and m.divergence_speed is None and m.divergence_margin is None
    assert m.reversal_speed is None and m.reversal_interval is None
    # as the stick model has it: without friction (reversal's definition) the locked wing's roll
    # rate keeps its sign, and its moment at rest stays finite far beyond the flexible wing's
    # divergence
    u = np.linspace(1.0, 150.0, 300)
    z, lk = np.zeros_like(u), np.ones(u.size, bool)
    frictionless = dict(start.start) | {"friction.sliding_moment": 0.0}
    p = start.model.rolling_rate(frictionless, u, z + eta, z, lk, np.ones_like(u))
    assert np.all(np.isfinite(p)) and np.all(p > 0.0)
    assert np.all(np.isfinite(start.model.rest_moment(start.start, u, z + eta, z, lk)))
    # no surface rotation, no reversal either
    assert mm.margins(start.start, 20.0, 0.0, 0.0).reversal_speed is None


def test_cheap_enough_for_once_a_second(start, capsys) -> None:
    mm = MarginModel.of(start)
    eta = start.cfg.eta_te
    ci = {K: 2.4e-4, "effectiveness.trailing_edge": 4e-3}
    mm.margins(start.start, 20.0, eta, 0.0, ci95=ci)
    n = 200
    t = time.perf_counter()
    for _ in range(n):
        mm.margins(start.start, 20.0, eta, 0.0, ci95=ci)
    ms = (time.perf_counter() - t) / n * 1e3
    with capsys.disabled():
        print(f"\nmargins with intervals: {ms:.3f} ms per call")
    assert ms < 50.0  # of a 1000 ms budget (about 0.2 ms on the dev machine)
