"""/rig/description carries exactly the values in force (issue 26): where a rig parameter is
recorded as derived (-1), the record's ``in_force`` has the value the twin's rig runs with."""

from __future__ import annotations

from pathlib import Path

import pytest
from std_msgs.msg import String

from rollwing_ros.aeroelastic.config import load_config
from rollwing_ros.aeroelastic.steady import SteadyAeroelastic
from rollwing_ros.interfaces.rig_description import DescriptionError, RigDescription
from rollwing_ros.rig.rig import calibrated_friction
from rollwing_ros.rig.twin_config import twin_from_dict
from rollwing_ros.ros.plumbing import qos
from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
from rollwing_ros.ros.plumbing.launch import NodeProcess, NodeSpec


def test_a_record_without_in_force_reads_as_empty_and_a_bad_one_is_refused() -> None:
    old = "config: experimental_rig\nseed: 0\norigin: 0.0\nstate_rate: 20.0\nparameters: {}\n"
    assert RigDescription.from_yaml(old).in_force == {}
    d = RigDescription("experimental_rig", 0, 0.0, 20.0, {}, {"friction.sliding_moment": 0.002})
    assert RigDescription.from_yaml(d.to_yaml()) == d
    with pytest.raises(DescriptionError, match="in_force"):
        RigDescription.from_yaml(old + "in_force: {friction.sliding_moment: abc}\n")


@pytest.mark.ros
def test_the_twin_records_the_calibrated_friction_it_runs_with(tmp_path: Path) -> None:
    """The default twin derives both friction moments from the start and stop speeds (Eqs.
    24-25); its record says -1 for them in ``parameters`` and their values in ``in_force``,
    equal to the same calibration done here. A given moment is recorded as given, not in
    ``in_force``."""
    cfg = load_config("experimental_rig")
    twin = twin_from_dict(cfg.extra["twin"])
    want = calibrated_friction(SteadyAeroelastic(cfg.build_lattice(), cfg.elastic_axis), cfg, twin)
    domain = fresh_domain_id()
    spec = NodeSpec("rollwing_ros.sim_node", parameters={"friction.sliding_moment": 0.001})
    sim = NodeProcess(spec, domain_id=domain, log_path=str(tmp_path / "sim.log")).start()
    try:
        with Graph(domain) as g:
            desc = g.collect(String, "/rig/description", qos.LATCHED)
            assert g.spin_until(lambda: desc, 30.0), sim.log()
            d = RigDescription.from_yaml(desc[0].data)
    finally:
        sim.stop()
    assert d.parameters["friction.breakaway_moment"] == -1.0
    assert d.parameters["friction.sliding_moment"] == 0.001
    assert d.in_force == {"friction.breakaway_moment": pytest.approx(want.breakaway, rel=1e-12)}
