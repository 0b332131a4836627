"""What the rig says to a command it refuses (apart from the rig, so that a module that checks
commands or parameters need not import the rig's model and kernels)."""

from __future__ import annotations


class CommandRejected(ValueError):
    """A command the rig refuses; the message is the reason (logged and counted by the node)."""
