"""python -m rollwing_ros.campaign: a test matrix over ROS 2, locally and on a Dask cluster
(real experiments: each run's twin, recorder and sweep in processes of their own)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from rollwing_ros import campaign

pytestmark = [pytest.mark.ros, pytest.mark.slow]

#: The start of the paper's r = 0 flexible test and of its r = 1 rigid one, a few points each.
QUICK = """name: {name}
eta_te: {{value: 5.0, unit: deg}}
gearing_ratio: {r}
spring_locked: {locked}
up: [8.0, 12.0]
down: [6.0]
settle: {{tolerance: 0.02, window: 1.0, dwell: 1.0, max_wait: 20.0, speed_tolerance: 0.05}}
"""


def matrix(tmp_path: Path, *extra: str) -> Path:
    (tmp_path / "q0.yaml").write_text(QUICK.format(name="q0", r=0.0, locked="false"))
    (tmp_path / "q1.yaml").write_text(QUICK.format(name="q1", r=1.0, locked="true"))
    f = tmp_path / "matrix.yaml"
    f.write_text(
        "name: quick\nruns:\n  - {profile: q0.yaml}\n  - {profile: q1.yaml}\n" + "".join(extra)
    )
    return f


def read(out: Path) -> dict:
    return json.loads((out / "campaign.json").read_text())


def test_runs_in_parallel_one_summary_and_a_failed_run_stops_nothing(tmp_path: Path) -> None:
    f = matrix(tmp_path, "  - {name: broken, profile: q0.yaml, sim: {no_such_parameter: 1.0}}\n")
    out = tmp_path / "out"
    from rollwing_ros.ros.plumbing.graph import fresh_domain_id

    lo = min(fresh_domain_id(), 200)
    rc = campaign.main(
        [
            "--matrix",
            str(f),
            "--workers",
            "2",
            "--out",
            str(out),
            "--quiet",
            "--domains",
            f"{lo}-{lo + 2}",
        ]
    )
    assert rc == 1  # one run failed
    s = read(out)
    runs = {r["name"]: r for r in s["runs"]}
    assert runs["q0"]["status"] == "ok" and runs["q1"]["status"] == "ok", s
    assert runs["q0"]["spring_locked"] is False and runs["q1"]["spring_locked"] is True
    assert runs["q0"]["points"] == runs["q1"]["points"] == 3
    assert runs["q0"]["start_speed"] == pytest.approx(12.0, abs=0.1)  # still at 8, rolling at 12
    assert "unknown parameter 'no_such_parameter'" in runs["broken"]["status"]
    assert s["failed"] == ["broken"] and s["workers"] == 2
    for name in ("q0", "q1"):
        assert (out / name / "comparison.json").exists() and (out / f"{name}.log").exists()
        # each run on a domain of --domains, in its bag's metadata
        meta = yaml.safe_load((out / name / "metadata.yaml").read_text())
        custom = meta["rosbag2_bagfile_information"]["custom_data"]
        assert int(custom["rollwing.ros_domain_id"]) in range(lo, lo + 3), custom
    # Figs. 16 and 17 in the manner of the paper: the flexible run, and the rigid one
    assert (out / "fig16_flexible.png").stat().st_size > 10_000
    assert (out / "fig17_rigid.svg").exists()
    assert "| broken |" in (out / "campaign.md").read_text()


def test_one_worker_starts_the_next_run_while_a_run_draws_its_comparison(tmp_path: Path) -> None:
    """--workers 1 bounds the runs recording at once: the next run starts once a run's log says
    its recording is over, while that run still draws its comparison (not after it)."""
    import re

    out = tmp_path / "out"
    rc = campaign.main(["--matrix", str(matrix(tmp_path)), "--workers", "1", "--out", str(out)])
    assert rc == 0
    q0, q1 = read(out)["runs"]  # (started and ended: epoch s)
    assert (q0["name"], q1["name"]) == ("q0", "q1") and q0["status"] == q1["status"] == "ok"
    said = re.search(r" recorded in ([\d.]+) s", (out / "q0.log").read_text())
    assert said is not None
    # q1 started after q0 had recorded (q0's own count starts after its imports: later still)
    assert q1["started"] > q0["started"] + float(said.group(1))
    assert q1["started"] < q0["ended"], "q1 waited for q0's comparison"


def test_the_same_campaign_as_tasks_on_a_dask_cluster_of_two_workers(tmp_path: Path) -> None:
    from distributed import LocalCluster

    f = matrix(tmp_path)
    out = tmp_path / "out"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True) as cluster:
        rc = campaign.main(
            ["--matrix", str(f), "--scheduler", cluster.scheduler_address, "--out", str(out)]
        )
    assert rc == 0
    s = read(out)
    assert [r["status"] for r in s["runs"]] == ["ok", "ok"]
    assert [r["points"] for r in s["runs"]] == [3, 3]
    raw = [json.loads(Path(r["bag"], "comparison.json").read_text())[0] for r in s["runs"]]
    assert [c["recorded_result"]["profile"] for c in raw] == ["q0", "q1"]


def test_bad_input_exits_2_with_a_reason(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert campaign.main(["--matrix", str(tmp_path / "none.yaml")]) == 2
    assert "none.yaml: cannot read" in capsys.readouterr().err
    assert campaign.main(["--workers", "0"]) == 2
    assert "--workers 0: between 1 and 64" in capsys.readouterr().err
    f = matrix(tmp_path)
    assert campaign.main(["--matrix", str(f), "--domains", "5-3"]) == 2
    assert "--domains='5-3': expected a range A-B" in capsys.readouterr().err
    assert campaign.main(["--matrix", str(f), "--workers", "2", "--domains", "7-7"]) == 2
    assert "domains 7-7: 1 for 2 runs at once" in capsys.readouterr().err
    rc = campaign.main(
        ["--matrix", str(f), "--scheduler", "tcp://127.0.0.1:9", "--out", str(tmp_path / "o")]
    )
    assert rc == 2
    assert "no Dask scheduler at tcp://127.0.0.1:9" in capsys.readouterr().err
