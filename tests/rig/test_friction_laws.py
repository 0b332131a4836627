"""The spindle's candidate friction laws (rig/loop.py, rig/rig.py DryFriction): off by default to
the last bit; the load factor moves the breakaway speed where M_b (1 + kappa q) meets the moment at
rest; with the Stribeck curve a rolling wing settles where the steady model balances M_f(p)."""

from __future__ import annotations

import copy
import functools
import importlib.util
import math
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
from scipy.optimize import brentq

from rollwing_ros.aeroelastic.config import RigConfig
from rollwing_ros.aeroelastic.friction import rest_moment
from rollwing_ros.aeroelastic.steady import rest_state, rolling_state
from rollwing_ros.rig import loop
from rollwing_ros.rig.rig import REGIME_ROLLING, REGIME_STUCK, CommandRejected, DryFriction, Rig
from rollwing_ros.rig.tunnel import TunnelModel
from rollwing_ros.rig.twin_config import twin_from_dict


@functools.cache
def _legacy_loop() -> ModuleType:
    """The loop as it was before the friction options (tests/rig/legacy_loop.py)."""
    path = Path(__file__).with_name("legacy_loop.py")
    spec = importlib.util.spec_from_file_location("legacy_loop", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _twin(cfg: RigConfig, **friction: object):
    base = cfg.extra["twin"]
    return twin_from_dict({**base, "friction": {**base["friction"], **friction}})


def _bits(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


@pytest.mark.parametrize("model", ["rom", "full"])
def test_the_default_options_run_the_old_kernel_to_the_last_bit(cfg, model: str) -> None:
    """The shipped twin (options absent) and one with the three options given as 0 run the same
    8 s as the loop before the options (legacy_loop.py, stepped on copies of the same arrays in
    the same chunks): a start (14 m/s), rolling, a stop (3 m/s) and sticking again; every state
    slot and every sample of the roll angle equal to the bit after every chunk."""
    legacy = _legacy_loop()
    absent = Rig(cfg, twin_from_dict({**cfg.extra["twin"], "aero_model": model}))
    zeros = twin_from_dict(
        {
            **cfg.extra["twin"],
            "aero_model": model,
            "friction": {
                **cfg.extra["twin"]["friction"],
                "load_factor": 0.0,
                "stribeck_speed": {"value": 0.0, "unit": "rad/s"},
                "viscous": 0,
            },
        }
    )
    given = Rig(cfg, zeros)
    tunnel = TunnelModel(time_constant=0.1, max_rate=20.0, max_speed=40.0)
    for rig in (absent, given):
        rig.set_tunnel(tunnel)
    st, par = absent._st.copy(), absent._par[: legacy.N_PAR].copy()
    fo, lti = copy.deepcopy(absent._fo), copy.deepcopy(absent._lti)
    out_t, out_phi = np.zeros(64), np.zeros(64)
    period, samples = absent.sensor.period, 0
    regimes = []
    for setpoint, seconds in ((14.0, 2.0), (3.0, 6.0)):
        for rig in (absent, given):
            rig.set_airspeed(setpoint)
        st[legacy.U_SET] = setpoint
        for _ in range(round(seconds / 0.05)):
            angles = [rig.advance(0.05).angle for rig in (absent, given)]
            n, _ = legacy.run_until(
                st,
                par,
                absent._kind,
                fo,
                lti,
                st[legacy.T] + 0.05,
                (samples + 1) * period,
                period,
                out_t,
                out_phi,
            )
            samples += n
            assert np.array_equal(_bits(absent._st), _bits(st))
            assert np.array_equal(_bits(given._st), _bits(st))
            # the true roll angle at the sample instants, and the R30A's reading of it
            assert len(angles[0]) == len(angles[1]) == n
            for rig in (absent, given):
                assert np.array_equal(_bits(rig._out_t[:n]), _bits(out_t[:n]))
                assert np.array_equal(_bits(rig._out_phi[:n]), _bits(out_phi[:n]))
            assert np.array_equal(_bits(angles[0]), _bits(angles[1]))
            regimes.append(absent.regime)
    # the run took the friction's every branch: held, broke away, rolled, stopped and held
    assert regimes[0] == REGIME_STUCK and REGIME_ROLLING in regimes and regimes[-1] == REGIME_STUCK


def _start_speed(rig: Rig) -> float:
    """Airspeed at the first chunk (10 ms) that ends rolling on a ramp of 0.1 m/s^2 to 16 m/s."""
    rig.set_tunnel(TunnelModel(time_constant=0.0, max_rate=0.1, max_speed=40.0))
    rig.set_airspeed(16.0)
    while rig.time < 160.0:
        rig.advance(0.01)
        if rig.regime == REGIME_ROLLING:
            return rig.state().airspeed
    raise AssertionError("the wing never started")


def _predicted_start(rig: Rig, cfg: RigConfig) -> float:
    """Where the loaded breakaway M_b (1 + kappa rho U^2/2) meets |M_aero| of both wings at rest
    (the rig's own steady rest moment)."""
    f = rig.friction

    def excess(u: float) -> float:
        moment = 2.0 * abs(rest_moment(rig.steady, cfg, u, cfg.eta_te, cfg.eta_le, False))
        return moment - f.breakaway * (1.0 + f.load_factor * 0.5 * cfg.air_density * u * u)

    return float(brentq(excess, 5.0, 14.5, xtol=1e-12))


def test_a_load_factor_raises_the_breakaway_speed_where_the_loaded_breakaway_meets_the_moment(
    cfg,
) -> None:
    """A given breakaway (the shipped calibration's, 10.3 m/s) with kappa = 0.002 1/Pa holds the
    wing to 11.27 m/s, where 2 |rest_moment| = M_b (1 + kappa q); unloaded it starts at 10.3 m/s
    as before, by the same prediction. Tolerance 3 mm/s: the chunk of 10 ms is 1 mm/s of ramp and
    the unsteady moment lags the steady one by 0.3-0.6 mm/s on this ramp (measured with 2 ms
    chunks); the load moves the start by 0.97 m/s."""
    breakaway = Rig(cfg, twin_from_dict(cfg.extra["twin"])).friction.breakaway
    starts = {}
    for kappa in (0.0, 0.002):
        rig = Rig(cfg, _twin(cfg, breakaway_moment=breakaway, load_factor=kappa))
        assert rig.friction.breakaway == breakaway and rig.friction.load_factor == kappa
        predicted = _predicted_start(rig, cfg)
        starts[kappa] = predicted
        assert _start_speed(rig) == pytest.approx(predicted, abs=3e-3)
    assert starts[0.0] == pytest.approx(10.3, abs=1e-9)
    assert starts[0.002] - starts[0.0] > 0.9


def test_a_calibrated_breakaway_with_a_load_factor_starts_at_the_start_speed(cfg) -> None:
    """Calibrated from start_speed (Eqs. 24-25) with a load factor, the breakaway at q = 0 is the
    moment at rest there over 1 + kappa q: in force at 10.3 m/s it is the moment at rest, so the
    wing still starts at the start speed; the sliding moment likewise at the stop speed."""
    kappa = 0.002
    rig = Rig(cfg, _twin(cfg, load_factor=kappa))
    f = rig.friction

    def at_rest(u: float) -> float:
        return 2.0 * abs(rest_moment(rig.steady, cfg, u, cfg.eta_te, 0.0, False))

    assert f.breakaway * f.load(cfg.air_density, 10.3) == pytest.approx(at_rest(10.3), rel=1e-14)
    assert f.sliding * f.load(cfg.air_density, 5.4) == pytest.approx(at_rest(5.4), rel=1e-14)
    assert f.breakaway < at_rest(10.3) / 1.1  # (the load is not negligible there: q = 65 Pa)
    assert _start_speed(rig) == pytest.approx(10.3, abs=3e-3)


def _steady_roll_rate(rig: Rig, cfg: RigConfig, u: float) -> float:
    """The roll rate p > 0 where the steady model balances the friction law: the steady rolling
    wing's p_bar is linear in the friction moment on rho U^2 c^3 of the right wing
    (rollwing_ros.aeroelastic.steady.rolling_state), here M_f(p) / (2 rho U^2 c^3) for both."""
    h = rig.steady.H
    b = h[:, 2] * cfg.eta_te + h[:, 3] * cfg.eta_le
    q = cfg.dynamic_pressure_scale(u)
    _, _, k_eff = rest_state(h, np.array([1.0 / cfg.lam(u)]), b, cfg.spring_locked)

    def rate(m_bar: float) -> float:
        p_bar = rolling_state(h, k_eff, b, np.array([m_bar]), cfg.spring_locked)[1][0]
        return float(p_bar) * u / cfg.chord

    p0, p1 = rate(0.0), rate(1.0)
    f = rig.friction
    load = 1.0 + f.load_factor * 0.5 * cfg.air_density * u * u
    drop = (f.breakaway - f.sliding) * load

    def law(p: float) -> float:  # Armstrong-Helouvry et al. (1994): static, Coulomb, viscous
        return f.sliding * load + drop * math.exp(-((p / f.stribeck_speed) ** 2)) + f.viscous * p

    return float(brentq(lambda p: p - p0 - (p1 - p0) * law(p) / (2.0 * q), 1e-9, p0, xtol=1e-15))


@pytest.mark.parametrize(
    "law",
    [
        {"stribeck_speed": 4.0, "viscous": 2e-4},
        {"stribeck_speed": 2.0, "load_factor": 0.002},
    ],
)
def test_with_a_stribeck_curve_the_wing_settles_where_the_steady_model_balances_it(
    cfg, law: dict
) -> None:
    """At 15 m/s the rolling wing settles at the p that solves the steady balance with
    M_f(p) = M_s + (M_b - M_s) exp(-(p/p_S)^2) + c_v p (times the load). Tolerance 1e-8
    relative: after 30 s (28 s at the constant speed, the roll's time constant I over the net
    damping about 1.2 s) the transient left is 1e-10 of the rate, and the dry law's steady state
    meets the steady model to 1e-12; the Stribeck and viscous parts move the rate by 4-22 %."""
    u = 15.0
    rig = Rig(cfg, _twin(cfg, **law))
    dry = Rig(cfg, twin_from_dict(cfg.extra["twin"]))
    for r in (rig, dry):
        r.set_tunnel(TunnelModel(time_constant=0.1, max_rate=20.0))
        r.set_airspeed(u)
        r.advance(30.0)
    p = rig.state().roll_rate
    assert rig.regime == REGIME_ROLLING
    assert p == pytest.approx(_steady_roll_rate(rig, cfg, u), rel=1e-8)
    assert abs(p / dry.state().roll_rate - 1.0) > 0.03
    # the friction in force is the law's at that rate
    f = rig.friction
    load = f.load(cfg.air_density, u)
    want = loop.friction_law(p, f.breakaway * load, f.sliding * load, f.stribeck_speed, f.viscous)
    assert rig.state().friction_moment == pytest.approx(want, rel=1e-6)


def test_set_friction_keeps_the_law_and_refuses_a_bad_one(cfg) -> None:
    """Changing the moments at run time keeps the law in force; a law out of bounds is refused
    (CommandRejected naming it) and changes nothing."""
    rig = Rig(cfg, _twin(cfg, load_factor=0.001, stribeck_speed=3.0, viscous=1e-4))
    rig.set_friction(0.004, 0.002)
    assert rig.friction == DryFriction(0.004, 0.002, 0.001, 3.0, 1e-4)
    par = rig._par
    assert par[loop.LOAD_Q] == 0.5 * cfg.air_density * 0.001
    assert (par[loop.P_STRIBECK], par[loop.C_VISCOUS]) == (3.0, 1e-4)
    for name, bad in (("load_factor", 0.2), ("stribeck_speed", -1.0), ("viscous", math.nan)):
        with pytest.raises(CommandRejected, match=f"friction.{name}"):
            rig.set_friction(0.004, 0.002, **{name: bad})
    assert rig.friction == DryFriction(0.004, 0.002, 0.001, 3.0, 1e-4)
    rig.set_friction(0.004, 0.002, stribeck_speed=0.0)
    assert rig._par[loop.P_STRIBECK] == 0.0 and rig.friction.load_factor == 0.001
