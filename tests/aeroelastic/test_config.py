"""Rig configurations (aeroelastic/config.py): the paper's kilogram-force units, refusals that name
the file and the problem."""

from __future__ import annotations

import numpy as np
import pytest

from rollwing_ros.aeroelastic.config import ConfigError, load_config
from rollwing_ros.aeroelastic.units import KGF


def test_config_units_are_kilogram_force() -> None:
    cfg = load_config("experimental_rig")
    assert cfg.torsional_stiffness == pytest.approx(0.032 * KGF)
    assert cfg.friction_moment == pytest.approx(0.00021 * KGF)
    assert cfg.eta_te == pytest.approx(np.radians(5.0))
    assert cfg.chord == pytest.approx(0.1016)


@pytest.mark.parametrize(
    "text,match",
    [
        ("geometry: [1, 2]\nstructure: {}\n", "geometry must be a mapping"),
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
