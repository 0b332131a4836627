"""The aeroelastic model (Eqs. 13-18, 23-25): steady vs marching vs ROM, stick rule, limits."""

from __future__ import annotations

import numpy as np
import pytest

from rollwing_ros.aeroelastic.config import ConfigError, load_config
from rollwing_ros.aeroelastic.friction import calibrate_friction
from rollwing_ros.aeroelastic.rom import ModalBasis, ReducedOrderStepper
from rollwing_ros.aeroelastic.steady import SteadyAeroelastic
from rollwing_ros.aeroelastic.stepping import FullOrderStepper, march_to_steady
from rollwing_ros.aeroelastic.units import KGF
from rollwing_ros.validation.rolling_cases import RigCurves


@pytest.fixture(scope="module")
def rig():
    """The experimental rig at a coarse lattice (fast)."""
    cfg = load_config("experimental_rig")
    cfg = cfg.with_(lattice=cfg.lattice.__class__(km=16, kn=6, n_wake=32))
    return cfg, SteadyAeroelastic(cfg.build_lattice(), cfg.elastic_axis)


@pytest.fixture(scope="module")
def basis(rig):
    return ModalBasis.compute(rig[1].aero)


def test_config_units_are_kilogram_force() -> None:
    cfg = load_config("experimental_rig")
    assert cfg.torsional_stiffness == pytest.approx(0.032 * KGF)
    assert cfg.friction_moment == pytest.approx(0.00021 * KGF)
    assert cfg.eta_te == pytest.approx(np.radians(5.0))
    assert cfg.chord == pytest.approx(0.1016)


@pytest.mark.parametrize(
    "text,match",
    [
        ("geometry: [1, 2]", "KeyError|TypeError|indices"),
        ("name: x\n", "geometry"),
        ("a: [unclosed", "YAML"),
    ],
)
def test_bad_config_names_file_and_problem(tmp_path, text: str, match: str) -> None:
    p = tmp_path / "bad.yaml"
    p.write_text(text)
    with pytest.raises(ConfigError, match=match) as err:
        load_config(p)
    assert str(p) in str(err.value)


def test_bad_unit_is_rejected(tmp_path) -> None:
    src = (load_config.__globals__["CONFIG_DIR"] / "experimental_rig.yaml").read_text()
    p = tmp_path / "u.yaml"
    p.write_text(src.replace("unit: kgf*m/rad", "unit: lbf*in/rad"))
    with pytest.raises(ConfigError, match="lbf"):
        load_config(p)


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


def test_rom_steady_state_within_half_percent(rig, basis) -> None:
    cfg, model = rig
    u = 15.0
    lam = cfg.lam(u)
    fr = cfg.friction_moment / cfg.dynamic_pressure_scale(u)
    direct = model.solve(lam, cfg.eta_te, 0.0, fr).p_bar[0]
    rom = ReducedOrderStepper(model.aero, cfg.elastic_axis, 32, basis)
    s, _ = march_to_steady(rom, 1 / lam, cfg.eta_te, 0.0, fr)
    assert s.p_bar == pytest.approx(direct, rel=0.005)


def test_rom_transient_converges_with_modes(rig, basis) -> None:
    cfg, model = rig
    from rollwing_ros.aeroelastic.stepping import solve_zero_inertia

    lam = cfg.lam(15.0)

    def hist(st, n=200):
        st.reset()
        out = []
        for _ in range(n):
            s = solve_zero_inertia(st.predict(cfg.eta_te, 0.0), 1 / lam, 0.0, False)
            st.commit(s.alpha, s.p_bar)
            out.append(s.p_bar)
        return np.array(out)

    full = hist(FullOrderStepper(model.aero, cfg.elastic_axis))
    errs = [
        np.abs(
            hist(ReducedOrderStepper(model.aero, cfg.elastic_axis, n, basis))[16:] - full[16:]
        ).max()
        for n in (4, 32)
    ]
    assert errs[1] < errs[0]
    assert errs[1] < 0.01 * abs(full[-1])


def test_reversal_lambda_is_the_sign_change_of_re(rig) -> None:
    _, model = rig
    for r in (-1.0, 0.0, 1.0):
        lam_r = model.reversal_lambda(1.0, r)
        lam = np.linspace(0.21 * lam_r, 1.8 * lam_r, 4001)
        flex = model.solve(lam, 1.0, r).helix
        rigid = model.solve(lam, 1.0, r, spring_locked=True).helix
        re = flex / rigid
        i = np.nonzero(np.diff(np.sign(re)))[0]
        assert i.size == 1
        assert lam[i[0]] <= lam_r <= lam[i[0] + 1]


def test_rigid_rig_has_no_reversal(rig) -> None:
    cfg, model = rig
    lam = np.linspace(0.01, 50.0, 500)
    for r in (-1.0, 0.0, 1.0):
        p = model.solve(lam, cfg.eta_te, r * cfg.eta_te, spring_locked=True).p_bar
        assert np.all(p > 0.0)


def test_re_tends_to_one_as_lambda_tends_to_zero(rig) -> None:
    _, model = rig
    for r in (-1.0, 0.0, 2.0):
        flex = model.solve(1e-6, 1.0, r).helix[0]
        rigid = model.solve(1e-6, 1.0, r, spring_locked=True).helix[0]
        assert flex / rigid == pytest.approx(1.0, abs=1e-5)


def test_stick_rule_at_the_start_speed(rig) -> None:
    cfg, model = rig
    curves = RigCurves(cfg, model)
    u_d = curves.start_speed(0.0, cfg.friction_moment)
    for u, stuck in ((u_d * 0.999, True), (u_d * 1.001, False)):
        fr = cfg.friction_moment / cfg.dynamic_pressure_scale(u)
        s = model.solve(cfg.lam(u), cfg.eta_te, 0.0, fr)
        assert bool(s.stuck[0]) is stuck
        if stuck:
            assert s.p_bar[0] == 0.0
        else:
            assert s.p_bar[0] > 0.0


def test_friction_calibration_round_trip(rig) -> None:
    cfg, model = rig
    m_d = calibrate_friction(model, cfg, 10.3, 0.0)
    assert RigCurves(cfg, model).start_speed(0.0, m_d) == pytest.approx(10.3, rel=1e-6)
    with pytest.raises(ValueError, match="start speed"):
        calibrate_friction(model, cfg, float("nan"), 0.0)


def test_divergence_is_reported_not_returned_as_numbers(rig) -> None:
    _, model = rig
    lam_d = model.divergence_lambda(rolling=False)
    assert np.isfinite(lam_d)
    s = model.solve(np.array([0.5 * lam_d, 1.5 * lam_d]), 1.0, 0.0, friction=1e3)
    assert not s.diverged[0] and s.diverged[1]
    assert np.isnan(s.p_bar[1]) and not s.stuck[1]


@pytest.mark.parametrize("lam", [0.0, -1.0, float("nan"), float("inf")])
def test_bad_lambda_raises(rig, lam: float) -> None:
    with pytest.raises(ValueError, match="lambda"):
        rig[1].solve(lam, 1.0, 0.0)
