"""The reduced-order model (aeroelastic/rom.py, Eqs. 17-18): steady state, transients against the
full-order model, the modal basis and the predict/commit guard."""

from __future__ import annotations

import numpy as np
import pytest

from rollwing_ros.aeroelastic.rom import ModalBasis, ReducedOrderStepper
from rollwing_ros.aeroelastic.stepping import AeroStepper, FullOrderStepper, march_to_steady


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


def test_rom_steady_state_is_exact_for_any_number_of_modes(rig, basis) -> None:
    """The static part (A + B)^{-1} E theta is exact, so without friction even 2 modes reach the
    direct steady roll rate (to rounding; the module's claim)."""
    cfg, model = rig
    lam = cfg.lam(15.0)
    direct = model.solve(lam, cfg.eta_te, 0.0).p_bar[0]
    for n in (2, 4):
        rom = ReducedOrderStepper(model.aero, cfg.elastic_axis, n, basis)
        s, _ = march_to_steady(rom, 1 / lam, cfg.eta_te, 0.0, 0.0)
        assert s.p_bar == pytest.approx(direct, rel=1e-10)


def test_retained_modes_keep_complex_pairs_whole(basis) -> None:
    z = basis.z
    assert np.all(np.diff(np.abs(z)) <= 1e-12)  # least damped first
    pairs = [n for n in range(1, 40) if abs(z[n - 1].imag) > 1e-12 and z[n] == np.conj(z[n - 1])]
    assert pairs, "the coarse lattice has complex modes"
    n = pairs[0]
    assert basis.retained(n) == n + 1  # n would split the pair z[n-1], z[n]
    assert basis.retained(n + 1) == n + 1
    assert basis.retained(10**6) == z.size and basis.retained(-3) == 0


def test_modal_basis_cache_round_trip(rig, basis, tmp_path) -> None:
    """The first call computes and writes the cache file, the second reads it back unchanged."""
    aero = rig[1].aero
    first = ModalBasis.cached(aero, tmp_path)
    assert len(list(tmp_path.glob("modal_basis_*.npz"))) == 1
    second = ModalBasis.cached(aero, tmp_path)
    for name in ("z", "x", "yt_b", "static"):
        assert np.array_equal(getattr(first, name), getattr(second, name))
    assert second.n_wing == basis.n_wing
    assert np.allclose(np.abs(second.z), np.abs(basis.z))


def test_rom_commit_needs_a_predict_first(rig, basis) -> None:
    cfg, model = rig
    rom = ReducedOrderStepper(model.aero, cfg.elastic_axis, 4, basis)
    assert isinstance(rom, AeroStepper)
    with pytest.raises(RuntimeError, match="predict"):
        rom.commit(0.0, 0.0)
    rom.predict(cfg.eta_te, 0.0)
    rom.commit(0.0, 0.0)
    with pytest.raises(RuntimeError, match="predict"):
        rom.commit(0.0, 0.0)
