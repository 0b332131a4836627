"""The re-fit's worker process gone mid-run (rollwing_ros.shadow_live.refit): the node is told
once, and what it goes on handing over is dropped, not queued for ever."""

from __future__ import annotations

import time

import numpy as np

from rollwing_ros.shadow_live.refit import Refit


def test_a_dead_worker_is_said_and_its_columns_are_dropped() -> None:
    refit = Refit(None)
    try:
        refit.start(None)
        refit._proc.kill()
        refit._proc.join(10.0)
        t = np.arange(100) * 1e-3
        deadline = time.monotonic() + 10.0
        while refit.error is None and time.monotonic() < deadline:
            refit.add("r30a", t, np.zeros(100), np.zeros(100))
            refit.poll()
            time.sleep(0.01)
        assert refit.error == "the re-fit process is gone"
        for _ in range(1000):
            refit.add("r30a", t, np.zeros(100), np.zeros(100))
        assert refit._outbox.qsize() <= 1  # at most what was in hand when it broke
        assert refit.poll() is None
    finally:
        refit.close(timeout=2.0)
