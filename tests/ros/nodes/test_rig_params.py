"""The sim node's parameter table: declared, described, applied at start and at run time from one
table of specs (rollwing_ros.ros.nodes.rig_params). No ROS graph needed."""

from __future__ import annotations

import pytest

from rollwing_ros.aeroelastic.config import ConfigError, load_config
from rollwing_ros.rig.rig import CommandRejected, Rig
from rollwing_ros.rig.safety import Interlock
from rollwing_ros.rig.twin_config import twin_from_dict
from rollwing_ros.ros.nodes import rig_params


@pytest.fixture(scope="module")
def base():
    cfg = load_config("experimental_rig")
    return cfg, twin_from_dict(cfg.extra.get("twin"))


def test_every_name_is_unique_and_described() -> None:
    names = [s.name for s in rig_params.SPECS] + [p.name for p in rig_params.NODE_PARAMS]
    assert len(names) == len(set(names))
    assert all(s.description for s in rig_params.SPECS)
    assert set(rig_params.BY_NAME) == {s.name for s in rig_params.SPECS}


def test_defaults_applied_give_back_the_configuration(base) -> None:
    cfg, twin = base
    assert rig_params.apply(cfg, twin, rig_params.defaults(cfg, twin)) == (cfg, twin)


def test_a_value_lands_in_its_field(base) -> None:
    cfg, twin = base
    cfg2, twin2 = rig_params.apply(
        cfg, twin, {"tunnel.max_speed": 30.0, "lattice.km": 20, "friction.sliding_moment": -1.0}
    )
    assert twin2.tunnel.max_speed == 30.0 and cfg2.lattice.km == 20
    assert twin2.friction.sliding_moment is None  # -1 stands for "calibrate"


def test_runtime_parameters_reach_the_running_rig(base) -> None:
    cfg, twin = base
    rig = Rig(cfg, twin)
    lock = Interlock(rig, twin.safety)
    runtime = {s.name for s in rig_params.SPECS if s.runtime}
    assert runtime == {
        "spring_locked",
        "roll_inertia",
        "friction.breakaway_moment",
        "friction.sliding_moment",
        "tunnel.time_constant",
        "tunnel.max_rate",
        "tunnel.max_speed",
        "max_deflection",
    }
    by = rig_params.BY_NAME
    by["tunnel.max_speed"].apply(lock, 30.0)
    assert rig.twin.tunnel.max_speed == 30.0
    by["max_deflection"].apply(lock, 0.2)
    assert rig.twin.max_deflection == 0.2
    by["friction.breakaway_moment"].apply(lock, 0.5)
    assert rig.friction.breakaway == 0.5
    by["spring_locked"].apply(lock, True)
    assert rig.state().spring_locked
    with pytest.raises(CommandRejected):
        rig.set_airspeed(31.0)  # beyond the lowered top speed
    # hard limits only lowered; -1 (derive/calibrate) only at start-up
    for name, value in (
        ("tunnel.max_speed", 41.0),
        ("max_deflection", 0.5),
        ("roll_inertia", -1.0),
    ):
        with pytest.raises(CommandRejected):
            by[name].apply(lock, value)


def test_safety_settings_are_start_up_parameters(base) -> None:
    cfg, twin = base
    names = {s.name for s in rig_params.SPECS if s.name.startswith("safety.")}
    assert names == {
        "safety.command_timeout",
        "safety.wall_grace",
        "safety.estop_deceleration",
        "safety.trip_roll_rate",
        "safety.trip_twist",
    }
    assert not any(rig_params.BY_NAME[n].runtime for n in names)
    _, twin2 = rig_params.apply(cfg, twin, {"safety.command_timeout": 0.0})
    assert twin2.safety.command_timeout == 0.0


@pytest.mark.parametrize(
    "name,value,limit",
    [("tunnel.max_speed", 200.0, "40 m/s"), ("max_deflection", 0.5, "0.349066 rad")],
)
def test_a_parameter_may_lower_a_hard_limit_never_raise_it(
    base, name: str, value: float, limit: str
) -> None:
    """Issue 26: tunnel.max_speed:=200 at start-up raised the rig's 40 m/s hard limit (the
    interlock's over-speed trip stood on it). The file's value is the ceiling; lower is fine."""
    cfg, twin = base
    with pytest.raises(ConfigError, match=f"{name} = .* above the hard limit of {limit}"):
        rig_params.apply(cfg, twin, {name: value})
    lowered = rig_params.apply(cfg, twin, {name: value / 10})
    assert rig_params.BY_NAME[name].get(*lowered) == value / 10
    assert rig_params.apply(cfg, twin, {name: rig_params.BY_NAME[name].get(cfg, twin)})


def test_an_in_range_lattice_beyond_the_memory_bound_is_refused_before_allocation(base) -> None:
    """Issue 26: lattice.km 400, kn 200, n_wake 2000 are each in their parameter ranges, together
    480,000 unknowns: a dense model of tens of TiB. Refused naming the sizes and the bound."""
    cfg, twin = base
    with pytest.raises(ConfigError, match=r"480000 unknowns .* above the bound of 4 GiB"):
        rig_params.apply(cfg, twin, {"lattice.km": 400, "lattice.kn": 200, "lattice.n_wake": 2000})


def test_the_lattice_sizes_are_checked_together(base) -> None:
    """km 20, kn 100, n_wake 20 is 4000 unknowns, inside the bound; applied one at a time it
    passed through km 20, kn 100, n_wake 80 (10,000 unknowns) and was refused."""
    cfg, twin = base
    cfg2, _ = rig_params.apply(
        cfg, twin, {"lattice.km": 20, "lattice.kn": 100, "lattice.n_wake": 20}
    )
    assert (cfg2.lattice.km, cfg2.lattice.kn, cfg2.lattice.n_wake) == (20, 100, 20)
