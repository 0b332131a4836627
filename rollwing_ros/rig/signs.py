"""The roll sign between the paper and ROS (apart from the rig, so that what converts a rig state to
messages or columns need not import the rig's model and kernels).

The paper's frame has p > 0 raising the right wing; REP 103, which the R30A sees and ROS
publishes, has roll positive right wing down.
"""

from __future__ import annotations

from typing import Any


def rep103_roll(value: Any) -> Any:
    """Paper-frame roll quantity (p > 0 raises the right wing) in REP 103 (right wing down)."""
    return -value
