"""A wake that decays at a steady state must not reach subnormal numbers: their arithmetic made
the full-order twin about three and a half times slower after ten seconds at 25 m/s (measured:
20x real time falling to 5.7x), which is why it ran slower in the node than in a short bench of
the rig alone. The kernels set parts below TINY to zero (rollwing_ros.aeroelastic.kernels)."""

from __future__ import annotations

import numpy as np
import pytest

from rollwing_ros.aeroelastic.config import load_config
from rollwing_ros.aeroelastic.kernels import TINY
from rollwing_ros.rig.rig import Rig
from rollwing_ros.rig.tunnel import TunnelModel
from rollwing_ros.rig.twin_config import twin_from_dict


@pytest.mark.parametrize("model", ["full", "rom"])
def test_no_subnormal_state_after_a_long_steady_roll(model: str) -> None:
    cfg = load_config("experimental_rig")
    rig = Rig(cfg, twin_from_dict({**cfg.extra["twin"], "aero_model": model}))
    rig.set_tunnel(TunnelModel(time_constant=0.1, max_rate=20.0))
    rig.set_airspeed(25.0)
    rig.advance(16.0)  # (the full-order wake reached subnormals after about 12 s)
    state = rig._fo[0] if model == "full" else rig._lti[0]
    small = np.abs(state[state != 0.0])
    assert small.size and not np.any(small < TINY), small.min()
