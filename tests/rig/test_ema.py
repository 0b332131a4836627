"""Exponential means (rig/ema.py): gain, noise and the running low-pass."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rollwing_ros.rig.ema import ema_gain, ema_sigma, low_pass


def test_gain_matches_a_first_order_low_pass() -> None:
    # A first-order low-pass of tau = 0.1 s sampled at 1 kHz closes 1 - exp(-0.01) of the gap
    # per sample; no filtering for tau = 0.
    assert ema_gain(1e-3, 0.1) == pytest.approx(1.0 - math.exp(-0.01), rel=1e-15)
    assert ema_gain(1e-3, 0.0) == 1.0


def test_low_pass_step_response_carries_over_batches() -> None:
    """The response to a unit step after n samples is 1 - (1 - a)^n, and splitting the samples
    into batches with the state carried over changes nothing."""
    a = 0.05
    state = np.array([0.0])
    y = low_pass(np.ones(100), a, state)
    assert y == pytest.approx(1.0 - (1.0 - a) ** np.arange(1, 101), rel=1e-12)
    assert state[0] == y[-1]
    split = np.array([0.0])
    parts = np.concatenate([low_pass(np.ones(k), a, split) for k in (30, 1, 69)])
    assert np.array_equal(parts, y)


def test_sigma_of_the_mean_over_white_noise() -> None:
    """sigma^2 a / (2 - a): checked on 400 000 samples of unit white noise (the standard error of
    the estimate is about 1 %, the tolerance 3 %)."""
    a = 0.05
    noise = np.random.default_rng(0).standard_normal(400_000)
    y = low_pass(noise, a, np.array([0.0]))[1000:]
    assert np.std(y) == pytest.approx(ema_sigma(1.0, a), rel=0.03)
    assert ema_sigma(2.0, 1.0) == 2.0  # gain 1: no averaging
