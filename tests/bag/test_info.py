"""``python -m rollwing_ros.bag info`` on a bag of R30A blocks (rollwing_ros.bag.info): a scanned
file says how many samples its blocks hold; one described from its summary counts messages only.
(The info table in general: tests/bag/test_salvage.py.)"""

from __future__ import annotations

import json
from pathlib import Path

from bag.r30a_bags import write_sweep

from rollwing_ros.bag.__main__ import main as bag_tool

LINE = "Topic: /r30a/block | Type: rollwing_msgs/msg/R30ABlock | Count: 75 |"


def test_a_scan_says_the_samples_of_the_blocks(tmp_path: Path, capsys) -> None:
    bag = write_sweep(tmp_path / "blocks", "blocks")
    assert bag_tool(["info", str(bag)]) == 0
    table = capsys.readouterr().out
    assert LINE in table and "Samples" not in table  # from its summary: messages only
    assert bag_tool(["info", str(bag), "--scan"]) == 0
    table = capsys.readouterr().out
    line = next(x for x in table.splitlines() if "/r30a/block" in x)
    assert LINE in line and line.endswith("QoS: reliable, volatile | Samples: 1500")
    assert "Samples" not in next(x for x in table.splitlines() if "/tunnel/state" in x)
    assert bag_tool(["info", str(bag), "--scan", "--json"]) == 0
    topics = json.loads(capsys.readouterr().out)["topics"]
    assert topics["/r30a/block"]["samples"] == 1500 and "samples" not in topics["/tunnel/state"]


def test_a_damaged_block_is_a_problem_of_the_scan(tmp_path: Path, capsys) -> None:
    bag = write_sweep(tmp_path / "damaged", "blocks", damaged=(3,))
    assert bag_tool(["info", str(bag), "--scan", "--json"]) == 1
    info = json.loads(capsys.readouterr().out)
    assert info["topics"]["/r30a/block"]["samples"] == 1480
    assert info["problems"] == [
        f"{bag / 'damaged_0.mcap'}: /r30a/block: a block undecodable (its samples not counted)"
    ]
