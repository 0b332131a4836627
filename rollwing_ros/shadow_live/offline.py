"""The live shadow's core on a recorded run, without ROS: the node's ShadowCore fed a run's
/tunnel/state, /wing/state and /r30a columns in stamp order, in chunks of sim time, as the node
takes them from its inboxes (rollwing_ros.shadow_live.node). Used by the benchmark
(scripts/bench/bench_shadow_live.py: the false-alarm and detection sections) and the tests."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from rollwing_ros.shadow_live.core import BLOCK, BlockResult, ShadowCore
from rollwing_ros.shadow_live.scales import scales_for
from rollwing_ros.shadow_live.start import twin_setup

#: Sim time (s) per chunk: what the node gathers between two polls at 50x.
CHUNK = 0.1

TOPICS = ("/tunnel/state", "/wing/state", "/r30a")


def nominal_core(rate: float) -> ShadowCore:
    """The core of the nominal twin with an R30A at ``rate`` Hz, its scales the default
    calibration's (shadow_live.scales)."""
    ts = twin_setup(None, None, rate)
    return ShadowCore(ts.cfg, ts.twin, 0.0, scales_for(ts.twin.r30a, BLOCK))


def feed_streams(
    core: ShadowCore,
    streams: Mapping[str, Any],
    until: float | None = None,
    start: float = 0.0,
    chunk: float = CHUNK,
    flush: bool = True,
) -> list[BlockResult]:
    """The samples of ``streams`` (topic -> columns with ``stamp_ns``: rollwing_ros.bag.columns)
    stamped in [start, until) through ``core`` in ``chunk`` s pieces, each topic's in turn;
    ``until`` defaults to the last R30A sample. Returns the blocks closed, the last one too
    unless ``flush`` is False (the run goes on)."""
    tun, w, r = (streams[t] for t in TOPICS)
    tt, tw, tr = (s.stamp_ns * 1e-9 for s in (tun, w, r))
    end = float(tr[-1]) + chunk if until is None else until
    edges = np.arange(start, end + 0.5 * chunk, chunk)
    if edges[-1] < end:
        edges = np.append(edges, end)
    ct, cw, cr = (np.searchsorted(t, edges) for t in (tt, tw, tr))
    out: list[BlockResult] = []
    for k in range(len(edges) - 1):
        a, b = ct[k], ct[k + 1]
        core.tunnel(tt[a:b], tun["airspeed_setpoint"][a:b], tun["airspeed"][a:b])
        a, b = cw[k], cw[k + 1]
        core.wing(tw[a:b], w["eta_te"][a:b], w["eta_le"][a:b], w["spring_locked"][a:b])
        a, b = cr[k], cr[k + 1]
        out += core.r30a(tr[a:b], r["roll_rate"][a:b], r["angle"][a:b], r["adc_code"][a:b])
    return out + core.flush() if flush else out
