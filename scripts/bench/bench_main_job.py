"""Benchmark of the main job and of the paper's campaign (prints figures; not a test).

  * the main job: ``python -m rollwing_ros.experiment`` (the paper's r = 0 flexible tunnel test,
    115 points) as a user runs it, ``--repeats`` times: wall time of the whole command and of the
    recording, the sim time it covered (the bag's R30A stamps), the sim-to-wall ratio, the R30A
    samples and messages lost (the recorder's counts in metadata.yaml, and gaps in the sample
    stamps), and how long the twin waited for its lossless readers (its last /diagnostics);
  * with ``--campaign``: ``python -m rollwing_ros.campaign`` on the paper's six tunnel tests with
    ``--workers`` 1 and 2: the wall time of the campaign and of each run (target: 2 minutes).

Usage: python scripts/bench/bench_main_job.py [--repeats N] [--profile NAME] [--campaign]
       [--workers N ...]
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml
from timing import Stats, figure

from rollwing_ros.bag.r30a import r30a_roll_rates
from rollwing_ros.bag.reader import read_bag


def main_job(profile: str, tmp: Path, k: int, sim_params: list[str]) -> dict[str, float]:
    t0 = time.monotonic()
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "rollwing_ros.experiment",
            "--profile",
            profile,
            "--quiet",
            "--bags",
            str(tmp),
            "--name",
            f"run{k}",
            *[a for p in sim_params for a in ("--sim-param", p)],
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    wall = time.monotonic() - t0
    if p.returncode != 0:
        raise SystemExit(f"the main job failed ({p.returncode}):\n{p.stdout[-2000:]}{p.stderr}")
    recorded = float(re.search(r"recorded in ([\d.]+) s", p.stdout).group(1))  # type: ignore[union-attr]
    bag = tmp / f"run{k}"
    data = read_bag(bag, ["/r30a", "/r30a/block", "/diagnostics"])
    stamps, _ = r30a_roll_rates(data)
    gaps = int(np.sum(np.round(np.diff(stamps) * 1e3).astype(int) - 1))
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    lost = {
        k.removeprefix("rollwing.lost"): v
        for k, v in meta["custom_data"].items()
        if k.startswith("rollwing.lost") and v not in ("0", 0)
    }
    waited = float("nan")
    for _, m in data.topic("/diagnostics"):
        for st in m.status:
            if st.name.startswith("rollwing_sim"):
                waited = float({kv.key: kv.value for kv in st.values}.get("flow_wait_s", "nan"))
    sim = float(stamps[-1] - stamps[0])
    points = len(json.loads((bag / "comparison.json").read_text())[0]["points"])
    figure(
        f"main job run {k}: {wall:.1f} s in all, recorded in {recorded:.1f} s; {sim:.0f} s of sim "
        f"time: {sim / recorded:.1f}x real time while recording ({sim / wall:.1f}x over the "
        f"whole command); {len(stamps)} R30A samples, stamp gaps {gaps}, lost {lost or 'none'}; "
        f"the twin waited {waited:.2f} s for its readers; {points} steady points"
    )
    return {"wall": wall, "recorded": recorded, "ratio": sim / recorded}


def campaign(tmp: Path, workers: int) -> None:
    out = tmp / f"campaign_{workers}"
    t0 = time.monotonic()
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "rollwing_ros.campaign",
            "--workers",
            str(workers),
            "--out",
            str(out),
            "--quiet",
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    wall = time.monotonic() - t0
    s = json.loads((out / "campaign.json").read_text())
    runs = ", ".join(f"{r['name']} {r['wall_s']:.0f} s ({r['status']})" for r in s["runs"])
    figure(
        f"campaign paper, --workers {workers}: {wall:.1f} s in all (target 120 s), exit "
        f"{p.returncode}; runs: {runs}"
    )


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--repeats", type=int, default=3, help="main job runs")
    ap.add_argument("--profile", default="r0_flexible")
    ap.add_argument("--campaign", action="store_true", help="also run the paper's campaign")
    ap.add_argument(
        "--sim-param", action="append", default=[], metavar="NAME:=VALUE", help="for the twin"
    )
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    args = ap.parse_args()
    if args.repeats < 0 or any(w < 1 for w in args.workers):
        ap.error("--repeats must be >= 0 and --workers >= 1")
    with tempfile.TemporaryDirectory() as d:
        runs = [main_job(args.profile, Path(d), k, args.sim_param) for k in range(args.repeats)]
        if runs:
            figure(
                f"main job, {args.repeats} runs: recorded in "
                + Stats([r["recorded"] for r in runs]).spread(" s", ".1f", n=False)
                + "; sim-to-wall while recording "
                + Stats([r["ratio"] for r in runs]).spread("x", ".1f", n=False)
                + "; whole command "
                + Stats([r["wall"] for r in runs]).spread(" s", ".1f", n=False)
            )
        if args.campaign:
            for w in args.workers:
                campaign(Path(d), w)


if __name__ == "__main__":
    main()
