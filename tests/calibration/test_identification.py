"""Identification verified: bags recorded by the twin (rollwing_ros.shadow_replay.run_twin, the
sim node's own rig and interlock, R30A noise on) under known, perturbed parameters give them back
through python -m rollwing_ros.calibrate, within the intervals it reports."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from rollwing_ros import calibrate
from rollwing_ros.aeroelastic.config import load_config
from rollwing_ros.calibration.parameters import BREAKAWAY, LE, SLIDING, STIFFNESS, TE
from rollwing_ros.calibration.stick_model import StickModel, starting_point
from rollwing_ros.rig.twin_config import twin_from_dict
from rollwing_ros.ros.nodes import rig_params
from rollwing_ros.shadow_replay import Command, description_dict, run_twin

#: The perturbation of the issue: stiffness -15 %, trailing-edge effectiveness 0.8, breakaway
#: friction +30 %, sliding friction -20 %.
FACTORS = {STIFFNESS: 0.85, BREAKAWAY: 1.3, SLIDING: 0.8}
TE_TRUE = 0.8
#: A tunnel quicker than the real one (lag 0.3 s, 4 m/s^2); 1.5 m/s steps up to 31 m/s and down
#: to 2.5 m/s, each held until the wing is steady: 5 s, 150 m / U at low speed, where the rolling
#: wing's aerodynamic damping (proportional to U) is weak and it takes longer to settle.
UP = [4.0 + 1.5 * k for k in range(19)]
DOWN = [29.5 - 1.5 * k for k in range(19)]


def dwell(u: float) -> float:
    return max(5.0, 150.0 / u)


def schedule(speeds: list[float], eta_te: float, eta_le: float) -> tuple[list[Command], float]:
    """One setpoint per speed held dwell(u) s, re-sent every 0.5 s (the command lease); the
    surfaces at the start, renewed likewise; then the tunnel run down. One controller, one
    sequence count."""
    cmds: list[Command] = []
    t = 0.0
    for u in [*speeds, 0.0]:
        end = t + (dwell(u) if u > 0.0 else 1.0)
        while t < end - 1e-9:
            cmds.append(Command(round(t, 9), "tunnel", (u,), "ident", len(cmds) + 1))
            cmds.append(Command(round(t, 9), "surfaces", (eta_te, eta_le), "ident", len(cmds) + 1))
            t += 0.5
        t = end
    return cmds, t


@pytest.fixture(scope="module")
def recorded(tmp_path_factory) -> tuple[dict[str, float], list[Path]]:
    cfg0 = load_config("experimental_rig")
    twin0 = twin_from_dict(cfg0.extra["twin"])
    nominal = starting_point(StickModel(cfg0), cfg0, twin0)
    truth = {
        STIFFNESS: nominal[STIFFNESS] * FACTORS[STIFFNESS],
        BREAKAWAY: nominal[BREAKAWAY] * FACTORS[BREAKAWAY],
        SLIDING: nominal[SLIDING] * FACTORS[SLIDING],
        TE: TE_TRUE,
        LE: 1.0,
    }
    values = {
        **truth,
        "aero_model": "rom",
        "r30a.sample_rate": 200.0,
        "tunnel.time_constant": 0.3,
        "tunnel.max_rate": 4.0,
    }
    cfg, twin = rig_params.apply(cfg0, twin0, values)
    d = tmp_path_factory.mktemp("identification")
    bags = []
    # r = +1 and -1: the two surfaces act together and against each other, which separates
    # their factors (r = 0 alone holds the leading edge: tests/test_calibrate.py)
    for r in (1.0, -1.0):
        cmds, until = schedule(UP + DOWN, cfg.eta_te, r * cfg.eta_te)
        bag = d / f"r{r:+.0f}"
        origin = 1.8e9
        run_twin(
            cfg,
            twin,
            cmds,
            until,
            seed=7,
            state_rate=20.0,
            origin=origin,
            bag_dir=bag,
            description=description_dict(cfg, twin, 7, origin, 20.0, "experimental_rig"),
        )
        bags.append(bag)
    return truth, bags


def test_perturbed_parameters_are_recovered_within_the_reported_intervals(
    recorded, tmp_path: Path
) -> None:
    truth, bags = recorded
    out = tmp_path / "cal"
    assert calibrate.main([*map(str, bags), "--out", str(out), "--quiet"]) == 0
    s = json.loads((out / "calibration.json").read_text())
    assert set(s["fitted"]) == set(truth) and not s["held"]
    for name, f in s["fitted"].items():
        print(f"{name}: {f['value']:.5g} +- {f['ci95']:.2g} (true {truth[name]:.5g})")
        err = abs(f["value"] - truth[name])
        assert err <= f["ci95"], (
            f"{name}: {f['value']:.5g} +- {f['ci95']:.2g}, true {truth[name]:.5g}"
        )
        assert f["ci95"] < 0.25 * truth[name], name  # an interval that says something
        assert f["recorded"] == pytest.approx(truth[name], rel=1e-9)
    assert all(math.isfinite(v) for row in s["correlation"]["matrix"] for v in row)


#: The candidate forms whose model contains the truth (the twin's law: breakaway above sliding,
#: the aerodynamics of the lattice): each must give the perturbed parameters back, its own extra
#: parameter found at the twin's value (0: off). The forms that tie sliding to breakaway or fix
#: the aerodynamics at the paper's 3-D ratios are other models by construction (their fit is
#: checked on events their own model made: tests/calibration/test_prediction.py).
CONTAINING = {
    "load": {"friction.load_factor": 0.0},
    "stribeck": {"friction.stribeck_speed": 0.0},
    "ramp_sliding": {"tunnel.ramp_rate": 0.0},
}
#: (breakaway_sliding and le_above_one are the twin's law with other bounds on the factors: the
#: test above runs the law, with the twin's bounds, which hold the truth inside.)


@pytest.mark.parametrize("name", sorted(CONTAINING))
def test_every_candidate_form_that_contains_the_twin_gives_its_parameters_back(
    recorded, tmp_path: Path, name: str
) -> None:
    truth, bags = recorded
    out = tmp_path / name
    argv = [*map(str, bags), "--form", name, "--steps", "100", "--quiet", "--out", str(out)]
    assert calibrate.main(argv) == 0
    s = json.loads((out / "calibration.json").read_text())
    for n, t in truth.items():
        f = s["fitted"][n]
        lo, hi = f["interval95"]
        # the stick model is not the twin (inertia, the R30A chain, the reduced-order
        # aerodynamics): a form is held to 2 % of the truth or its interval, whichever is wider
        assert min(lo, t * 0.98) <= t <= max(hi, t * 1.02), (name, n, f, t)
        assert hi - lo < 0.25 * t, (name, n)
    for n, t in CONTAINING[name].items():
        f = s["fitted"].get(n) or s["held"][n]
        scale = {"friction.load_factor": 2e-4, "friction.stribeck_speed": 0.5}.get(n, 0.5)
        assert abs(f["value"] - t) < scale, (name, n, f)
