"""Exponential means: the discrete first-order low-pass the R30A's conditioner uses twice (its
excitation reference, rollwing_ros.rig.rvdt, and the tracker's peak level,
rollwing_ros.rig.rate_tracker).

An exponential mean of gain a, y_k = y_{k-1} + a (x_k - y_{k-1}), sampled every T approximates a
first-order low-pass of time constant tau when a = 1 - exp(-T / tau) (exact for a signal held
between samples). Over white noise of standard deviation sigma its output has the variance
sigma^2 a / (2 - a) (the sum of the geometric series a^2 sum_k (1 - a)^(2k)).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit


def ema_gain(period: float, time_constant: float) -> float:
    """Gain of the exponential mean that approximates a first-order low-pass of ``time_constant``
    sampled every ``period`` (1, no filtering, for a time constant of 0)."""
    return 1.0 - math.exp(-period / time_constant) if time_constant > 0.0 else 1.0


@njit(cache=True)
def ema_sigma(sigma: float, gain: float) -> float:
    """Standard deviation of an exponential mean of gain ``gain`` over white noise of ``sigma``."""
    return sigma * math.sqrt(gain / (2.0 - gain))


@njit(cache=True)
def low_pass(x: Any, gain: float, state: Any) -> Any:
    """Exponential mean of gain ``gain`` of the samples ``x``; ``state[0]`` carries the filter's
    output over batches (in and out)."""
    out = np.empty_like(x)
    y = state[0]
    for i in range(x.shape[0]):
        y += gain * (x[i] - y)
        out[i] = y
    state[0] = y
    return out
