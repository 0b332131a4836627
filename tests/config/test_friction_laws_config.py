"""The friction's candidate laws as configuration (``twin: friction:`` of the rig files and the sim
node's ``friction.*`` parameters): off by default, documented in the shipped files with their
defaults, and a bad value refused in one line that names the key. No ROS graph needed."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from rollwing_ros.aeroelastic.config import CONFIG_DIR, ConfigError, load_config
from rollwing_ros.rig.twin_config import FRICTION_LAWS, FrictionSpec, TwinConfig, twin_from_dict
from rollwing_ros.ros.nodes import rig_params

LAWS = ("load_factor", "stribeck_speed", "viscous")


def test_the_laws_are_off_by_default_and_the_shipped_files_document_their_defaults(
    tmp_path: Path,
) -> None:
    """Each law is 0 unless given; each shipped file carries the three keys commented out, with
    their defaults: uncommented, the file gives the same twin."""
    assert set(FRICTION_LAWS) == set(LAWS)
    assert all(getattr(FrictionSpec(), k) == 0.0 for k in LAWS)
    for path in sorted(CONFIG_DIR.glob("*.yaml")):
        text = path.read_text()
        keys = "|".join(("twin", "friction", *LAWS))
        pattern = re.compile(rf"^(\s*)# ( *)(({keys}):.*)$", re.M)
        assert {m.group(4) for m in pattern.finditer(text)} >= set(LAWS), path.name
        if "\ntwin:" in text:  # only the keys: the sections are there
            pattern = re.compile(rf"^(\s*)# ( *)(({'|'.join(LAWS)}):.*)$", re.M)
        opened = tmp_path / path.name
        opened.write_text(pattern.sub(r"\1\2\3", text))
        shipped = twin_from_dict(load_config(path).extra.get("twin"))
        uncommented = load_config(opened).extra.get("twin")
        assert uncommented is not None and all(k in uncommented["friction"] for k in LAWS)
        assert twin_from_dict(uncommented) == shipped
        assert all(getattr(shipped.friction, k) == 0.0 for k in LAWS)


def test_values_and_units_are_read_into_the_friction_spec() -> None:
    twin = twin_from_dict(
        {
            "friction": {
                "load_factor": {"value": 0.004, "unit": "1/Pa"},
                "stribeck_speed": {"value": 2.5, "unit": "rad/s"},
                "viscous": 3e-5,
            }
        }
    )
    f = twin.friction
    assert (f.load_factor, f.stribeck_speed, f.viscous) == (0.004, 2.5, 3e-5)
    assert twin_from_dict({"friction": {"load_factor": 0.1, "viscous": 0}}).friction == (
        FrictionSpec(load_factor=0.1)
    )


BAD = [
    ("load_factor", "-0.001", "outside 0..0.1"),
    ("load_factor", "0.2", "outside 0..0.1"),
    ("load_factor", ".nan", "must be finite"),
    ("load_factor", ".inf", "must be finite"),
    ("load_factor", '"0.01"', "must be a number"),
    ("load_factor", "true", "must be a number"),
    ("load_factor", "{value: 0.01, unit: 1/kPa}", "unit: 1/Pa"),
    ("stribeck_speed", "-1.0", "outside 0..100"),
    ("stribeck_speed", "150.0", "outside 0..100"),
    ("stribeck_speed", "{value: .nan, unit: rad/s}", "must be finite"),
    ("stribeck_speed", "{value: 1.0, unit: deg/s}", "unit: rad/s"),
    ("viscous", "-1.0e-5", "outside 0..0.1"),
    ("viscous", "0.5", "outside 0..0.1"),
    ("viscous", "-.inf", "must be finite"),
]


@pytest.mark.parametrize("key,value,why", BAD)
def test_a_bad_value_in_the_rig_file_is_refused_in_one_line_naming_the_key(
    tmp_path: Path, key: str, value: str, why: str
) -> None:
    shipped = (CONFIG_DIR / "experimental_rig.yaml").read_text()
    stop = "    stop_speed: {value: 5.4, unit: m/s}"
    assert stop in shipped
    p = tmp_path / "rig.yaml"
    p.write_text(shipped.replace(stop, f"{stop}\n    {key}: {value}", 1))
    cfg = load_config(p)
    with pytest.raises(ConfigError) as err:
        twin_from_dict(cfg.extra.get("twin"))
    message = str(err.value)
    assert f"twin.friction.{key}" in message and why in message and "\n" not in message


@pytest.mark.parametrize(
    "key,value",
    [
        ("load_factor", -0.001),
        ("load_factor", 0.11),
        ("load_factor", math.nan),
        ("stribeck_speed", -2.0),
        ("stribeck_speed", 101.0),
        ("stribeck_speed", math.inf),
        ("viscous", -1e-6),
        ("viscous", 0.2),
        ("viscous", math.nan),
    ],
)
def test_a_bad_value_as_a_node_parameter_is_refused_in_one_line_naming_it(
    key: str, value: float
) -> None:
    """Through the sim node's table (rig_params.apply: ``-p friction.<key>:=...`` at start-up)
    and its params-file check (check_overrides: an experiment's or calibration's params file)."""
    cfg = load_config("experimental_rig")
    twin = twin_from_dict(cfg.extra["twin"])
    name = f"friction.{key}"
    with pytest.raises(ConfigError) as err:
        rig_params.apply(cfg, twin, {name: value})
    assert name in str(err.value) and "\n" not in str(err.value)
    with pytest.raises(ConfigError) as err:
        rig_params.check_overrides({name: value}, "params.yaml")
    assert f"params.yaml: {name} = " in str(err.value) and "\n" not in str(err.value)


def test_the_node_parameters_map_onto_the_friction_spec_with_its_bounds() -> None:
    """friction.load_factor (1/Pa), friction.stribeck_speed (rad/s), friction.viscous (N m s/rad):
    start-up parameters, range 0 .. the spec's bound, default the file's (0), recorded in
    /rig/description's parameters; a value lands in its field."""
    cfg = load_config("experimental_rig")
    twin = twin_from_dict(cfg.extra["twin"])
    units = {"load_factor": "1/Pa", "stribeck_speed": "rad/s", "viscous": "N m s/rad"}
    for key in LAWS:
        spec = rig_params.BY_NAME[f"friction.{key}"]
        assert (spec.lo, spec.hi, spec.unit) == (0.0, FRICTION_LAWS[key][0], units[key])
        assert not spec.runtime
        assert rig_params.defaults(cfg, twin)[spec.name] == 0.0
        _, twin2 = rig_params.apply(cfg, twin, {spec.name: spec.hi / 2})
        assert getattr(twin2.friction, key) == spec.hi / 2
        assert twin2 == TwinConfig(**{**vars(twin), "friction": twin2.friction})
    assert rig_params.apply(cfg, twin, rig_params.defaults(cfg, twin)) == (cfg, twin)
