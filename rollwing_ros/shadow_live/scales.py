"""What a block's residual is normalised by: the calibration's scatter of a roll rate and the
R30A's noise in a block.

* **The calibration's scatter.** Calibration weighs a steady roll rate p by
  max(RATE_REL |p|, RATE_ABS) (rollwing_ros.calibration.measurements) and estimates beside the
  parameters a model discrepancy sigma_rate (rad/s, rollwing_ros.calibration.posterior: the
  likelihood's variance is the weight squared plus sigma_rate squared). A shadow started from a
  calibration (its calibration.json, ``posterior.sigma_rate_median``) takes both; the nominal
  twin takes the weight alone (sigma_rate 0).
* **The noise of a block.** The median of a block's residuals carries part of the R30A's noise;
  it is measured, not assumed: the channel of the twin's R30A model, with its noise, is run at
  rest beside the same channel without noise for :data:`NOISE_RUN` s of sim time, and the
  standard deviation of the block medians of their difference is the block's noise. The same run
  gives the per-sample noise of the difference's first differences (for the noise-change check)
  and how often two consecutive ADC codes are equal (for the stuck-code check).

The scale of a block whose twin rolls at p is sqrt(max(RATE_REL |p|, RATE_ABS)^2 + sigma_rate^2
+ noise^2).
"""

from __future__ import annotations

import functools
import json
import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from rollwing_ros.calibration.measurements import RATE_ABS, RATE_REL
from rollwing_ros.rig.r30a import R30AChannel, R30AModel

#: Sim time of the noise run, s.
NOISE_RUN = 60.0
#: Sim time of a noise run at a rest angle (diff_noise_at), s, and the angle step it is kept by.
REST_RUN = 10.0
REST_STEP = 0.25


class ScalesError(ValueError):
    """A calibration file that does not give the scales: the message names it and why."""


@dataclass(frozen=True)
class Scales:
    """The scales a shadow normalises by (module docstring); all rad/s except ``same_code``."""

    sigma_rate: float
    block_noise: float
    diff_noise: float
    #: Fraction of consecutive samples with the same ADC code in the noise run (1: no noise).
    same_code: float
    source: str

    def scale(self, predicted_rate: float) -> float:
        w = max(RATE_REL * abs(predicted_rate), RATE_ABS)
        return math.sqrt(w * w + self.sigma_rate**2 + self.block_noise**2)


def noise_run(
    model: R30AModel, block: float, seed: int = 12345, angle: float = 0.0, run: float = NOISE_RUN
) -> tuple[float, float, float]:
    """(block-median noise, first-difference noise, same-code fraction) of the channel at rest
    at ``angle`` (rad)."""
    n = max(round(run * model.sample_rate), 8)
    t = (np.arange(n) + 1.0) / model.sample_rate
    phi = np.full(n, float(angle))
    noisy = R30AChannel(model, seed).sample_batch(t, phi)
    quiet_model = replace(model, noise_rms=0.0, excitation_noise_rms=0.0)
    quiet = R30AChannel(quiet_model, 0).sample_batch(t, phi)
    d = noisy.roll_rate - quiet.roll_rate
    per = max(round(block * model.sample_rate), 1)
    m = (n // per) * per
    med = np.median(d[:m].reshape(-1, per), axis=1) if m else np.zeros(1)
    skip = min(int(model.sample_rate), n // 4)  # the tracker's start-up
    diff = np.diff(d[skip:])
    same = float(np.mean(noisy.adc_code[1:] == noisy.adc_code[:-1]))
    return float(np.std(med[1:])), float(np.std(diff)), same


@functools.lru_cache(maxsize=512)
def _diff_noise_at(model: R30AModel, key: int) -> float:
    return noise_run(model, 1.0, angle=math.radians(key * REST_STEP), run=REST_RUN)[1]


def diff_noise_at(model: R30AModel, angle: float) -> float:
    """First-difference noise (rad/s) of the channel at rest at ``angle`` (rad): the
    characteristic's slope there sets it (a rest near a peak is noisier). Cached by
    :data:`REST_STEP` deg."""
    return _diff_noise_at(model, round(math.degrees(angle) / REST_STEP))


def read_sigma_rate(path: str | Path) -> float:
    """sigma_rate (rad/s) from a calibrate output (calibration.json, or its directory)."""
    p = Path(path)
    if p.is_dir():
        p = p / "calibration.json"
    try:
        data = json.loads(p.read_text())
    except OSError as err:
        raise ScalesError(f"{p}: {err.strerror or err}") from err
    except json.JSONDecodeError as err:
        raise ScalesError(f"{p}: not a calibration.json ({err.msg} at line {err.lineno})") from err
    post = data.get("posterior") if isinstance(data, dict) else None
    value: Any = post.get("sigma_rate_median") if isinstance(post, dict) else None
    if value is None:
        raise ScalesError(f"{p}: no posterior.sigma_rate_median (not written by calibrate?)")
    try:
        v = float(value)
    except (TypeError, ValueError) as err:
        raise ScalesError(f"{p}: posterior.sigma_rate_median {value!r} is not a number") from err
    if not (math.isfinite(v) and v >= 0.0):
        raise ScalesError(f"{p}: posterior.sigma_rate_median {v} is not a finite scale >= 0")
    return v


def scales_for(model: R30AModel, block: float, calibration: str | Path | None = None) -> Scales:
    """The scales for a twin's R30A and, if given, a calibration's discrepancy."""
    sigma = read_sigma_rate(calibration) if calibration is not None else 0.0
    b, d, same = noise_run(model, block)
    src = f"calibration {calibration}" if calibration is not None else "the nominal twin"
    return Scales(sigma, b, d, same, src)
