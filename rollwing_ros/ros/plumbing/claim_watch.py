"""What a controller reads from the twin's /safety/status about its own claim and the twin's
life (rollwing_ros.rig.safety: a stop voids every claim and its reset restarts nothing, ISO
13850; the twin sends the status on every change and at least once a second). The sweep and the
gearing node stop on what these say."""

from __future__ import annotations

from typing import Any

from rollwing_msgs.msg import SafetyStatus


def claim_voided(status: Any, epoch: int | None) -> str:
    """Why a claim granted in claim epoch ``epoch`` (None: none granted yet) no longer holds
    under ``status`` (a SafetyStatus): an emergency stop latched, or a later epoch (a stop and
    its reset since). Empty while it holds."""
    if status.state == SafetyStatus.STATE_ESTOP:
        return f"emergency stop: {status.reason}"
    if epoch is not None and status.claim_epoch != epoch:
        return (
            f"the claim was voided by an emergency stop, since reset (claim epoch "
            f"{epoch} -> {status.claim_epoch})"
        )
    return ""


def twin_silent(silent: float, timeout: float) -> str:
    """Why a twin whose status has been silent for ``silent`` wall seconds is taken for gone
    (more than ``timeout``); empty otherwise."""
    if silent <= timeout:
        return ""
    return (
        f"the twin's /safety/status has been silent for {silent:.1f} s (it comes at least once "
        f"a second; twin_timeout {timeout:g} s): the twin is gone or hung"
    )
