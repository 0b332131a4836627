"""The R30A channel's parameters (:class:`R30AModel`), apart from the channel itself
(rollwing_ros.rig.r30a), so that what only reads a rig's configuration (the sweep's plan checks,
say) does not load the compiled tracker with it."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class R30AModel:
    """Parameters of the sensor and its conditioner (SI)."""

    sample_rate: float = 1000.0
    excitation_voltage: float = 3.0
    sensitivity: float = 0.131  # V/V per rad: 2.29 mV/V/deg
    gain: float = 20.0
    adc_bits: int = 16
    adc_range: float = 10.0
    noise_rms: float = 1.0e-3
    excitation_noise_rms: float = 1.0e-3
    excitation_filter_time: float = 0.1
    rate_bandwidth: float = 10.0
    linear_range: float = math.radians(30.0)

    def __post_init__(self) -> None:
        for name in (
            "sample_rate",
            "excitation_voltage",
            "sensitivity",
            "gain",
            "adc_range",
            "rate_bandwidth",
            "linear_range",
        ):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"R30A {name} must be positive and finite (got {v})")
        for name in ("noise_rms", "excitation_noise_rms", "excitation_filter_time"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f"R30A {name} must be >= 0 (got {v})")
        if not (4 <= self.adc_bits <= 32):
            raise ValueError(f"R30A adc_bits must lie in 4..32 (got {self.adc_bits})")
