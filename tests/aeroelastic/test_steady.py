"""The steady aeroelastic solution (aeroelastic/steady.py, Eqs. 13-16, 23): reversal, the rigid
limit, divergence and refusals."""

from __future__ import annotations

import numpy as np
import pytest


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
