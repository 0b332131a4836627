"""Serve what is ready on an executor, no more: a loop that polls its own inboxes spins the
executor only for the rest (services, parameters, latched status, timers).

rclpy's ``spin_once`` serves at most one ready callback and builds a wait set each time it finds
none (about half a millisecond with a node's services and parameters): spinning three times in a
row to catch a burst costs three wait sets when nothing is there, which is almost always.
:func:`serve_ready` stops at the first look that finds nothing; further ready callbacks of the
same look come from the executor's pending iterator without a new wait set.
"""

from __future__ import annotations

from rclpy.executors import (
    ConditionReachedException,
    Executor,
    ShutdownException,
    TimeoutException,
)


def serve_ready(executor: Executor, most: int) -> int:
    """Run up to ``most`` callbacks that are ready now (no waiting); returns how many ran.
    A callback's exception is raised, as spin_once raises it."""
    done = 0
    while done < most:
        try:
            handler = executor.wait_for_ready_callbacks(0.0)[0]
        except (ShutdownException, TimeoutException, ConditionReachedException):
            return done
        handler()
        error = handler.exception()
        if error is not None:
            raise error
        handler.result()
        done += 1
    return done


__all__ = ["serve_ready"]
