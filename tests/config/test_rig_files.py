"""Rig configuration files are typed (issue 26): a boolean is a boolean, a number a finite number,
a lattice size a whole number whose model fits the stated memory bound; each refusal names the
file and the key. No ROS graph needed."""

from __future__ import annotations

from pathlib import Path

import pytest

from rollwing_ros.aero.lattice import (
    BYTES_PER_UNKNOWN_SQUARED,
    MAX_LATTICE_BYTES,
    MAX_UNKNOWNS,
    Lattice,
    memory_problem,
)
from rollwing_ros.aeroelastic.config import CONFIG_DIR, ConfigError, load_config
from rollwing_ros.rig.twin_config import twin_from_dict

SHIPPED = (CONFIG_DIR / "experimental_rig.yaml").read_text()


def variant(tmp_path: Path, old: str, new: str) -> Path:
    """The shipped experimental rig with one line changed."""
    assert old in SHIPPED, old
    p = tmp_path / "rig.yaml"
    p.write_text(SHIPPED.replace(old, new, 1))
    return p


@pytest.mark.parametrize(
    "old,new,match",
    [
        # bool("false") is True: the quoted flag ran the rigid case
        ("spring_locked: false", 'spring_locked: "false"', "structure.spring_locked must be true"),
        ("spring_locked: false", "spring_locked: 0", "structure.spring_locked must be true"),
        ("elastic_axis: 0.25", "elastic_axis: .nan", "structure.elastic_axis must be finite"),
        ("elastic_axis: 0.25", 'elastic_axis: "0.25"', "structure.elastic_axis must be a number"),
        ("gearing_ratio: 0.0", "gearing_ratio: .inf", "controls.gearing_ratio must be finite"),
        ("km: 40", "km: 40.5", "lattice.km must be a whole number"),
        ("km: 40", "km: .inf", "lattice.km must be a whole number"),
        ("n_wake: 80", "n_wake: true", "lattice.n_wake must be a whole number"),
        ("relaxation: 0.992", "relaxation: .nan", "lattice.relaxation must be finite"),
        ("hinge_rule: overlap", "hinge_rule: both", "lattice.hinge_rule must be overlap or"),
        ("effectiveness: 1.0}", "effectiveness: .nan}", "trailing_edge.effectiveness must be"),
        ("rom_modes: 32", "rom_modes: 32.5", "twin.rom_modes must be a whole number"),
        ("torsion_inertia: 0.0", "torsion_inertia: .inf", "twin.torsion_inertia must be finite"),
        ("time_constant: 1.5", "time_constant: .nan", "twin.tunnel.time_constant must be"),
        ("adc_bits: 16", 'adc_bits: "16"', "twin.r30a.adc_bits must be a whole number"),
        ("gain: 20.0", "gain: .nan", "twin.r30a.gain must be finite"),
        ("gain: 20.0", "gian: 20.0", r"twin.r30a: unknown keys \['gian'\]"),
        ("density: {value: 1.225", "density: {value: true", "True is not a number"),
        ("km: 40, kn: 10, n_wake: 80", "km: 400, kn: 200, n_wake: 80", "96000 unknowns"),
        ("name: experimental_rig", "name: experimental_rig\nfriktion: {}", "unknown sections"),
        ("  torsion_damping: 0.0", "  torsion_dampng: 0.0", "twin: unknown keys"),
    ],
)
def test_a_wrong_value_names_the_file_and_the_key(
    tmp_path: Path, old: str, new: str, match: str
) -> None:
    p = variant(tmp_path, old, new)
    with pytest.raises(ConfigError, match=match) as err:
        cfg = load_config(p)
        twin_from_dict(cfg.extra.get("twin"))
    assert str(p) in str(err.value) or "twin" in match or "r30a" in match


def test_the_shipped_files_are_typed_and_load() -> None:
    for path in CONFIG_DIR.glob("*.yaml"):
        cfg = load_config(path)
        twin_from_dict(cfg.extra.get("twin"))
        assert isinstance(cfg.spring_locked, bool)


def test_sliding_above_a_given_breakaway_is_refused() -> None:
    with pytest.raises(ConfigError, match=r"sliding_moment 0\.5 N m is above .* 0\.1 N m"):
        twin_from_dict({"friction": {"breakaway_moment": 0.1, "sliding_moment": 0.5}})


def test_the_memory_bound_is_stated_and_checked_before_allocation() -> None:
    """The bound: MAX_LATTICE_BYTES of the model's dense eigenproblem (BYTES_PER_UNKNOWN_SQUARED
    per N^2, measured). The paper's lattice is far inside; one unknown more than MAX_UNKNOWNS is
    refused by Lattice itself as well as by the configuration."""
    assert BYTES_PER_UNKNOWN_SQUARED * MAX_UNKNOWNS**2 <= MAX_LATTICE_BYTES
    assert BYTES_PER_UNKNOWN_SQUARED * (MAX_UNKNOWNS + 1) ** 2 > MAX_LATTICE_BYTES
    assert memory_problem(40, 10, 80) is None  # N = 1200, 0.16 GB
    # the in-range request: 286 GiB and more
    problem = memory_problem(400, 200, 2000)
    assert problem is not None and "480000 unknowns" in problem and "4 GiB" in problem
    n_wake = MAX_UNKNOWNS - 40  # kn = 1: N = 40 + n_wake
    assert memory_problem(40, 1, n_wake) is None
    assert memory_problem(40, 1, n_wake + 1) is not None
    with pytest.raises(ValueError, match="above the bound"):
        Lattice.wing(span=1.0, root=0.1, km=40, kn=1, n_wake=n_wake + 1)
