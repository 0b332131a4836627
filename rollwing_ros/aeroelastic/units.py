"""Units of the paper's parameters, converted to SI on load.

The paper writes stiffness in "kg m/rad" and friction in "kg m": kilogram-force units of the
gravitational-metric system (1 kgf = 9.80665 N). The reversal speeds it reports confirm this reading
(see REPRODUCTION.md, `experiment.units_check`).
"""

from __future__ import annotations

from typing import Any

#: Standard gravity, N per kgf.
KGF = 9.80665

_FACTORS = {
    "N*m/rad": 1.0,
    "kgf*m/rad": KGF,
    "N*m": 1.0,
    "kgf*m": KGF,
    "m": 1.0,
    "cm": 0.01,
    "m/s": 1.0,
    "m/s^2": 1.0,
    "s": 1.0,
    "rad/s": 1.0,
    "rad": 1.0,
    "deg": 0.017453292519943295,
    "kg/m^3": 1.0,
    "kg*m^2": 1.0,
}


def to_si(quantity: Any, expected: tuple[str, ...]) -> float:
    """Convert ``{value: x, unit: u}`` (or a bare number in the first expected unit) to SI.

    Raises:
        ValueError: unknown or unexpected unit, or a value that is not a finite number.
    """
    if isinstance(quantity, dict):
        if set(quantity) != {"value", "unit"}:
            raise ValueError(
                f"a quantity needs exactly 'value' and 'unit' (got {sorted(quantity)})"
            )
        value, unit = quantity["value"], quantity["unit"]
    else:
        value, unit = quantity, expected[0]
    if unit not in expected:
        raise ValueError(f"unit {unit!r} is not one of {', '.join(expected)}")
    if isinstance(value, bool):  # (float(True) is 1.0: a flag is not a quantity)
        raise ValueError(f"{value!r} is not a number")
    try:
        v = float(value)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{value!r} is not a number") from err
    if v != v or v in (float("inf"), float("-inf")):
        raise ValueError(f"{value!r} is not a finite number")
    return v * _FACTORS[unit]
