"""Which change of the rig a departure looks like, from the residual's pattern since its onset.

The blocks from the CUSUM's onset on (rollwing_ros.shadow_live.cusum) are sorted by regime:
*mismatched* blocks (the twin rolls where the rig is stuck, or the other way: a start or a stop
at another speed than the twin's) and *rolling* blocks (both roll, and steadily: both rates
moved by less than a scale since the block before, so that a wing still accelerating after a
late breakaway does not count as a rolling point). On the rolling ones three
explanations are scored by the median of their squared normalised residuals (the median, so that
the few blocks where a twin starts or stops a step apart from the rig do not decide):

* the twin as it is (the nominal);
* the twin's roll rate times one factor k (the median of m / p): what a change of a control
  surface's effectiveness does (the rolling moment of Eq. 15 is linear in eta_te and eta_le, so a
  factor on the effectiveness scales the roll rate of a rigid wing exactly, of a flexible one
  nearly), or of the stiffness far from reversal;
* the same twin with the torsion spring locked, run beside (the rigid curve of Figs. 10-15).

The cause is

* ``spring_lock`` when the rigid twin explains the rolling blocks best and leaves under
  :data:`EXPLAINED` of the nominal's score;
* ``effectiveness`` when the factor does, with k off 1 by more than :data:`FACTOR_MIN`;
* ``friction`` when the rolling blocks agree with the twin (median normalised square below
  :data:`AGREE`) and the departure is in mismatched blocks: the rig starts or stops elsewhere,
  and rolls as the twin does once it rolls (breakaway and sliding friction, Eqs. 24-25);
* undecided (None) while there are fewer than :data:`ROLLING_MIN` rolling blocks and the
  mismatched blocks leave friction and effectiveness both open (a lower effectiveness also
  starts the wing later), and ``unknown`` when nothing explains the rolling blocks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

EXPLAINED = 0.25
FACTOR_MIN = 0.05
AGREE = 4.0
ROLLING_MIN = 3


@dataclass(frozen=True)
class Evidence:
    """One block as the classification sees it."""

    measured: float  # rad/s, block mean (sign aligned)
    predicted: float
    rigid: float | None
    scale: float
    twin_rolling: bool
    rig_rolling: bool
    steady: bool = True


@dataclass(frozen=True)
class Cause:
    cause: str | None  # None: not told yet
    message: str
    factor: float | None = None


def classify(blocks: list[Evidence]) -> Cause:
    """The cause the blocks since the onset point to (module docstring)."""
    mism = [b for b in blocks if b.twin_rolling != b.rig_rolling]
    late = sum(1 for b in mism if b.twin_rolling)
    early = len(mism) - late
    roll = [b for b in blocks if b.twin_rolling and b.rig_rolling and b.steady]
    where = ""
    if mism:
        parts = []
        if late:
            parts.append(f"stuck in {late} blocks where the twin rolls")
        if early:
            parts.append(f"rolling in {early} blocks where the twin is stuck")
        where = "the rig is " + " and ".join(parts)
    if len(roll) < ROLLING_MIN:
        if not mism:
            return Cause(None, "the residual departs; its pattern does not tell yet")
        return Cause(
            None,
            f"{where}: a start or stop at another speed, from friction or from an effectiveness "
            "(the rolling points will tell)",
        )
    m = np.array([b.measured for b in roll])
    p = np.array([b.predicted for b in roll])
    s = np.array([b.scale for b in roll])
    nominal = float(np.median(((m - p) / s) ** 2))
    pp = float(p @ p)
    k = float(np.median(m / p)) if pp > 0.0 and np.all(p != 0.0) else 1.0
    prop = float(np.median(((m - k * p) / s) ** 2))
    rigid_ok = all(b.rigid is not None for b in roll)
    rigid = (
        float(np.median(((m - np.array([b.rigid for b in roll], dtype=float)) / s) ** 2))
        if rigid_ok
        else np.inf
    )
    n = len(roll)
    if nominal < AGREE:
        if mism:
            return Cause(
                "friction",
                f"{where}, and rolls as the twin does ({n} rolling blocks agree): the breakaway "
                "or sliding friction has changed",
            )
        return Cause("unknown", "the residual departs in rolling blocks that agree on average")
    if rigid < prop and rigid < EXPLAINED * nominal:
        return Cause(
            "spring_lock",
            f"the rolling rates follow the rigid wing's (the spring locked) over {n} blocks: "
            f"{rigid:.1f} against {nominal:.1f} for the flexible twin (median square, scales)",
        )
    if prop < EXPLAINED * nominal and abs(k - 1.0) > FACTOR_MIN:
        return Cause(
            "effectiveness",
            f"the rolling rates are {k:.3f} times the twin's over {n} blocks: a control "
            "surface's effectiveness (or the stiffness) has changed"
            + (f"; {where}" if where else ""),
            k,
        )
    return Cause("unknown", f"no single change explains the {n} rolling blocks")
