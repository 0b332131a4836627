"""The twin's section of the YAML (rig/twin_config.py): defaults, units and refusals."""

from __future__ import annotations

import math

import pytest

from rollwing_ros.aeroelastic.config import ConfigError
from rollwing_ros.aeroelastic.units import KGF
from rollwing_ros.rig.r30a import R30AModel
from rollwing_ros.rig.twin_config import TwinConfig, twin_from_dict


def test_absent_section_and_keys_take_the_defaults() -> None:
    assert twin_from_dict(None) == TwinConfig()
    assert twin_from_dict({}) == TwinConfig()
    d = TwinConfig()
    assert (d.aero_model, d.friction.start_speed, d.friction.stop_speed) == ("full", 10.3, 5.4)
    assert d.friction.breakaway_moment is None and d.roll_inertia is None


def test_units_are_converted_to_si(cfg) -> None:
    """kgf m friction (1 kgf = 9.80665 N), cm lengths, degrees; bare numbers are in the first
    unit the key expects."""
    twin = twin_from_dict(
        {
            "front_body_length": {"value": 12.0, "unit": "cm"},
            "friction": {
                "breakaway_moment": {"value": 0.0002, "unit": "kgf*m"},
                "sliding_moment": 0.001,
            },
            "max_deflection": {"value": 10.0, "unit": "deg"},
            "tunnel": {"max_speed": 30.0},
            "r30a": {"sample_rate": 500, "adc_bits": 12.0},
        }
    )
    assert twin.front_body_length == pytest.approx(0.12, rel=1e-15)
    assert twin.friction.breakaway_moment == pytest.approx(0.0002 * KGF, rel=1e-15)
    assert twin.friction.sliding_moment == 0.001  # N m
    assert twin.max_deflection == pytest.approx(math.radians(10.0), rel=1e-15)
    assert twin.tunnel.max_speed == 30.0 and twin.tunnel.time_constant == 1.5
    # R30A values take the types of the model's fields.
    assert twin.r30a == R30AModel(sample_rate=500.0, adc_bits=12)
    assert isinstance(twin.r30a.adc_bits, int)
    # The shipped configuration parses to its stated values.
    shipped = twin_from_dict(cfg.extra["twin"])
    assert (shipped.aero_model, shipped.rom_modes) == ("rom", 32)
    assert shipped.max_deflection == pytest.approx(math.radians(20.0))


@pytest.mark.parametrize(
    "raw,match",
    [
        ({"aero_model": "vlm"}, "aero_model"),
        ({"rom_modes": 0}, "rom_modes"),
        ({"roll_inertia": -1.0}, "roll_inertia"),
        ({"max_deflection": {"value": 60.0, "unit": "deg"}}, "max_deflection"),
        ({"torsion_damping": -0.1}, "torsion"),
        ({"friction": {"start_speed": {"value": 10.0, "unit": "km/h"}}}, "km/h"),
        ({"tunnel": {"max_rate": 0.0}}, "max rate"),
        ({"r30a": {"gain": -1.0}}, "gain"),
    ],
)
def test_bad_values_raise_config_errors(raw: dict, match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        twin_from_dict(raw)
