"""Control-surface effectiveness factors (rollwing_ros.aero.lattice.ControlSurface.effectiveness):
1.0 is the paper's model; a factor k on a surface is, in every model form, the same as rotating
that surface by k times as much."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from rollwing_ros.aero.lattice import ControlSurface
from rollwing_ros.aero.uvlm import transfer_matrix
from rollwing_ros.aeroelastic.config import CONFIG_DIR, ConfigError, RigConfig, load_config
from rollwing_ros.aeroelastic.steady import SteadyAeroelastic
from rollwing_ros.rig.rig import Rig
from rollwing_ros.rig.tunnel import TunnelModel
from rollwing_ros.rig.twin_config import twin_from_dict
from rollwing_ros.ros.nodes import rig_params


@pytest.fixture(scope="module")
def cfg() -> RigConfig:
    return load_config("experimental_rig")


def with_effectiveness(cfg: RigConfig, te: float, le: float) -> RigConfig:
    assert cfg.te is not None and cfg.le is not None
    return cfg.with_(te=replace(cfg.te, effectiveness=te), le=replace(cfg.le, effectiveness=le))


def test_the_shipped_rig_is_the_papers_model(cfg) -> None:
    assert cfg.te is not None and cfg.le is not None
    assert (cfg.te.effectiveness, cfg.le.effectiveness) == (1.0, 1.0)
    plain = replace(cfg.build_lattice(), te=ControlSurface(cfg.te.chord_fraction))
    assert np.array_equal(transfer_matrix(plain), transfer_matrix(cfg.build_lattice()))


def test_a_factor_scales_its_column_of_the_transfer_matrix_only(cfg) -> None:
    t1 = transfer_matrix(cfg.build_lattice())
    tk = transfer_matrix(with_effectiveness(cfg, 0.8, 0.6).build_lattice())
    assert np.array_equal(tk[:, :2], t1[:, :2])
    assert np.allclose(tk[:, 2], 0.8 * t1[:, 2], rtol=0, atol=1e-15)
    assert np.allclose(tk[:, 3], 0.6 * t1[:, 3], rtol=0, atol=1e-15)


def test_steady_model_with_a_factor_is_the_model_at_the_scaled_rotation(cfg) -> None:
    k_te, k_le = 0.8, 0.6
    scaled = with_effectiveness(cfg, k_te, k_le)
    a = SteadyAeroelastic(scaled.build_lattice(), cfg.elastic_axis)
    b = SteadyAeroelastic(cfg.build_lattice(), cfg.elastic_axis)
    lam = cfg.lam(np.linspace(5.0, 30.0, 11))
    eta_te, eta_le = math.radians(5.0), math.radians(-5.0)
    sa = a.solve(lam, eta_te, eta_le, friction=1e-3)
    sb = b.solve(lam, k_te * eta_te, k_le * eta_le, friction=1e-3)
    for name in ("alpha", "p_bar", "moment_at_rest"):
        assert np.allclose(getattr(sa, name), getattr(sb, name), rtol=1e-12, atol=1e-15), name
    assert np.array_equal(sa.stuck, sb.stuck)


def test_the_time_domain_twin_takes_the_factor_too(cfg) -> None:
    """The ROM twin marched to steady state: factor 0.7 on the trailing edge at 5 deg rolls as
    the paper's model at 3.5 deg (friction given, not calibrated, so it is the same in both)."""
    raw = {**cfg.extra["twin"], "aero_model": "rom"}
    raw["friction"] = {"breakaway_moment": 4e-3, "sliding_moment": 3e-3}
    twin = twin_from_dict(raw)
    rates = []
    for c, eta in ((with_effectiveness(cfg, 0.7, 1.0), 5.0), (cfg, 3.5)):
        rig = Rig(c, twin)
        rig.set_tunnel(TunnelModel(time_constant=0.1, max_rate=20.0))
        rig.set_surfaces(math.radians(eta), 0.0)
        rig.set_airspeed(16.0)
        rig.advance(8.0)
        rates.append(rig.state().roll_rate)
    assert abs(rates[0]) > 1.0
    assert rates[0] == pytest.approx(rates[1], rel=1e-9)


def test_factor_from_the_yaml_and_as_a_node_parameter(cfg, tmp_path) -> None:
    src = (CONFIG_DIR / "experimental_rig.yaml").read_text()
    path = tmp_path / "rig.yaml"
    path.write_text(src.replace("effectiveness: 1.0}", "effectiveness: 0.85}", 1))
    assert load_config(path).te.effectiveness == 0.85
    path.write_text(src.replace("effectiveness: 1.0}", "effectiveness: -0.5}", 1))
    with pytest.raises(ConfigError, match="effectiveness must lie in"):
        load_config(path)
    twin = twin_from_dict(cfg.extra["twin"])
    values = rig_params.defaults(cfg, twin)
    assert values["effectiveness.trailing_edge"] == 1.0
    c2, _ = rig_params.apply(cfg, twin, {"effectiveness.leading_edge": 0.5})
    assert c2.le.effectiveness == 0.5 and c2.te.effectiveness == 1.0
    bare = cfg.with_(le=None)
    with pytest.raises(ConfigError, match="no le surface"):
        rig_params.apply(bare, twin, {"effectiveness.leading_edge": 0.5})
    assert rig_params.apply(bare, twin, {"effectiveness.leading_edge": 1.0})[0].le is None
