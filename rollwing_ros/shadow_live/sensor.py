"""Checks of the R30A itself, apart from the physics: a stuck code, a jump, a noise change.

They look at what the transducer reports rather than at the roll rate the twin predicts, so a
sensor fault is named as one and not taken for a change of the rig:

* **Stuck code.** The ADC code of a channel with noise changes from sample to sample; the noise
  run (rollwing_ros.shadow_live.scales) measures how often two consecutive codes are equal, q.
  A run of n equal codes has probability q^(n-1); a run longer than :func:`stuck_samples` (q^(n-1)
  below :data:`STUCK_PROBABILITY`, and at least :data:`STUCK_MIN` samples) is a stuck code. A
  channel without noise (q = 1) is stuck when its code stays put for :data:`STUCK_MOTION` s while
  the twin's code moves by more than one count.
* **Jump.** The measured angle minus the twin's (wrapped to +-pi) is the sensor's offset. A
  block median that steps by more than :data:`JUMP_ANGLE` rad from the one before (beyond what
  the block's roll-rate residual moves it by) and then
  stays within half of that for :data:`JUMP_BLOCKS` blocks, all with roll rates that agree
  (normalised residual within :data:`JUMP_AGREE`), is a jump in the reading (a roll rate that
  differs makes the offset drift, block after block, and a stop elsewhere moves it).
  Not judged where the sign of the track is not known (a stop at the characteristic's peak:
  rollwing_ros.calibration.direction), where the measured angle may be the mirror image.
* **Noise.** While both the twin and the rig are at rest, the standard deviation of the first
  differences of the residual over its value in a noise run at the rest angle (the
  characteristic's slope there sets the noise, rollwing_ros.shadow_live.scales.diff_noise_at);
  beyond :data:`NOISE_RATIO` in
  :data:`NOISE_BLOCKS` consecutive rest blocks the noise has changed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

STUCK_PROBABILITY = 1e-12
STUCK_MIN = 20
STUCK_MOTION = 0.2
JUMP_ANGLE = 0.01
JUMP_BLOCKS = 2
JUMP_AGREE = 3.0
NOISE_RATIO = 2.0
NOISE_BLOCKS = 4


def stuck_samples(same_code: float) -> float:
    """Samples of one code that make a stuck code (inf for a channel without noise)."""
    if not (0.0 <= same_code < 1.0):
        return math.inf
    if same_code == 0.0:
        return float(STUCK_MIN)
    return max(float(STUCK_MIN), 1.0 + math.log(STUCK_PROBABILITY) / math.log(same_code))


@dataclass
class SensorFinding:
    cause: str  # sensor_stuck, sensor_jump, sensor_noise
    message: str


@dataclass
class SensorChecks:
    """The three checks, fed block by block (module docstring)."""

    same_code: float
    diff_noise: float
    sample_rate: float
    _code: int | None = None
    _run: int = 0
    _twin_lo: int = 0
    _twin_hi: int = 0
    _offset: float | None = None
    _jumped: int = 0
    _step: tuple[float, float, float] | None = None
    _noisy: int = 0
    found: list[SensorFinding] = field(default_factory=list)

    def stuck(self, codes: NDArray[Any], twin_codes: NDArray[Any], stamp: float) -> None:
        """Follow the run of equal measured codes (and the twin's code range over it)."""
        c = np.asarray(codes, dtype=np.int64)
        tc = np.asarray(twin_codes, dtype=np.int64)
        if c.shape[0] == 0:
            return
        change = np.nonzero(c[1:] != c[:-1])[0]
        continues = self._code is not None and c[0] == self._code and change.shape[0] == 0
        if continues:
            self._run += c.shape[0]
            self._twin_lo = min(self._twin_lo, int(tc.min())) if tc.size else self._twin_lo
            self._twin_hi = max(self._twin_hi, int(tc.max())) if tc.size else self._twin_hi
        else:
            start = int(change[-1]) + 1 if change.shape[0] else 0
            self._run = c.shape[0] - start
            seg = tc[start:] if tc.shape[0] == c.shape[0] else tc
            self._twin_lo = int(seg.min()) if seg.size else 0
            self._twin_hi = int(seg.max()) if seg.size else 0
        self._code = int(c[-1])
        need = stuck_samples(self.same_code)
        moving = self._twin_hi - self._twin_lo > 1
        if self._run >= need or (moving and self._run >= STUCK_MOTION * self.sample_rate):
            self._find(
                "sensor_stuck",
                f"the R30A's ADC code has stayed at {self._code} for {self._run} samples "
                f"({self._run / self.sample_rate:.2f} s) up to t = {stamp:.2f} s"
                + (", while the twin's code moved" if moving else "")
                + f" (a noisy channel repeats a code {100 * self.same_code:.0f} % of the time)",
            )

    def jump(self, angle_residual: float, agrees: bool, stamp: float, drift: float = 0.0) -> None:
        """Take a block's median of measured minus predicted angle (rad, wrapped), whether its
        roll rates agree (a stop or a start elsewhere moves the offset too; only a step while
        the rates agree is the sensor's), and ``drift``: how far the block's rate residual
        moves the offset over the block (rad; a step is what it does not explain)."""
        if not math.isfinite(angle_residual) or not agrees:
            self._offset, self._step, self._jumped = None, None, 0
            return
        last, self._offset = self._offset, angle_residual
        if last is None:
            return
        if self._step is not None:
            level, at, size = self._step
            if abs(angle_residual - level) < 0.5 * JUMP_ANGLE:
                self._jumped += 1
                if self._jumped >= JUMP_BLOCKS:
                    self._find(
                        "sensor_jump",
                        f"the R30A's angle stepped by {math.degrees(size):+.2f} deg against the "
                        f"twin's at t = {at:.2f} s and stayed there",
                    )
                return
            self._step, self._jumped = None, 0
        step = angle_residual - last
        if abs(step - drift) > JUMP_ANGLE:
            self._step, self._jumped = (angle_residual, stamp, step), 0

    def forget_offset(self) -> None:
        """The track's sign is not known (a stop at the peak): start the offset afresh."""
        self._offset, self._step, self._jumped = None, None, 0

    def noise(self, diff_std: float, expected: float, at_rest: bool, stamp: float) -> None:
        """Take a block's first-difference std of the residual (rad/s), the noise run's at the
        rest angle, and whether both rest."""
        if not at_rest or not math.isfinite(diff_std) or expected <= 0.0:
            self._noisy = 0 if not at_rest else self._noisy
            return
        ratio = diff_std / expected
        self._noisy = self._noisy + 1 if ratio > NOISE_RATIO else 0
        if self._noisy >= NOISE_BLOCKS:
            self._find(
                "sensor_noise",
                f"the R30A's noise is {ratio:.1f} times the model's at rest (t = {stamp:.2f} s)",
            )

    def _find(self, cause: str, message: str) -> None:
        if not any(f.cause == cause for f in self.found):
            self.found.append(SensorFinding(cause, message))
