"""Bad input to ``python -m rollwing_ros.shadow``: a clear message on stderr naming what is
wrong, exit 2, never a traceback, nothing written."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from rclpy.serialization import deserialize_message, serialize_message
from shadow_replay.helpers import Shadowed, Synthetic, copy_bag, params_file, shadow_cli
from std_msgs.msg import String


def refused(sh: Shadowed, *words: str) -> None:
    assert sh.code == 2, (sh.code, sh.stderr)
    assert sh.stderr.startswith("shadow: "), sh.stderr
    assert "Traceback" not in sh.stderr
    for w in words:
        assert w in sh.stderr, (w, sh.stderr)
    assert not (sh.out / "shadow.json").exists()


def test_a_path_that_is_no_bag(tmp_path: Path) -> None:
    refused(shadow_cli([str(tmp_path / "nowhere"), "--out", str(tmp_path / "o")]), "no such bag")
    (tmp_path / "notes").mkdir()
    (tmp_path / "notes" / "a.txt").write_text("hello")
    refused(shadow_cli([str(tmp_path / "notes"), "--out", str(tmp_path / "o")]), "no .mcap file")


def test_a_damaged_bag(tmp_path: Path) -> None:
    bag = tmp_path / "damaged"
    bag.mkdir()
    (bag / "damaged_0.mcap").write_bytes(b"\x89MCAP0\r\n" + bytes(range(256)) * 40)
    refused(shadow_cli([str(bag), "--out", str(tmp_path / "o")]), "no /r30a", "/tunnel/state")


@pytest.mark.parametrize(
    ("drop", "words"),
    [
        (("/tunnel/state",), ("no /tunnel/state",)),
        (("/r30a",), ("no /r30a",)),
        (("/tunnel/command", "/surfaces/command"), ("no /tunnel/command", "nothing to replay")),
    ],
)
def test_a_bag_without_what_a_shadow_needs(
    synthetic: Synthetic, tmp_path: Path, drop: tuple[str, ...], words: tuple[str, ...]
) -> None:
    bag = copy_bag(synthetic.bag, tmp_path / "cut", drop=drop)
    refused(shadow_cli([str(bag), "--out", str(tmp_path / "o")]), *words)


@pytest.mark.parametrize(
    ("content", "words"),
    [
        (None, ("params file", "cannot read")),
        ("rollwing_sim: [unclosed", ("params file", "not valid YAML")),
        ("- just\n- a list\n", ("expected a mapping",)),
        ("other_node:\n  ros__parameters: {x: 1}\n", ("no parameters for rollwing_sim",)),
        (
            yaml.safe_dump({"rollwing_sim": {"ros__parameters": {"torsional_stifness": 0.3}}}),
            ("unknown parameter 'torsional_stifness'", "did you mean 'torsional_stiffness'"),
        ),
        (
            yaml.safe_dump({"/**": {"ros__parameters": {"tunnel": {"max_rate": 500.0}}}}),
            ("'tunnel.max_rate' = 500.0", "outside its range"),
        ),
        (
            yaml.safe_dump({"rollwing_sim": {"ros__parameters": {"air_density": "thick"}}}),
            ("'air_density' = 'thick'", "expected a float"),
        ),
        (
            yaml.safe_dump({"rollwing_sim": {"ros__parameters": {"aero_model": "exact"}}}),
            ("aero_model",),
        ),
    ],
)
def test_a_bad_params_file(
    synthetic: Synthetic, tmp_path: Path, content: str | None, words: tuple[str, ...]
) -> None:
    f = tmp_path / "params.yaml"
    if content is not None:
        f.write_text(content)
    refused(
        shadow_cli([str(synthetic.bag), "--params-file", str(f), "--out", str(tmp_path / "o")]),
        *words,
    )


def test_a_description_naming_an_unknown_config(synthetic: Synthetic, tmp_path: Path) -> None:
    def rename(topic: str, data: bytes) -> bytes:
        if topic != "/rig/description":
            return data
        m = deserialize_message(data, String)
        desc = yaml.safe_load(m.data)
        desc["config"] = "no_such_rig"
        return bytes(serialize_message(String(data=yaml.safe_dump(desc))))

    bag = copy_bag(synthetic.bag, tmp_path / "renamed", edit=rename)
    refused(
        shadow_cli([str(bag), "--out", str(tmp_path / "o")]),
        "/rig/description names rig configuration 'no_such_rig'",
    )


def test_a_description_with_an_unknown_parameter(synthetic: Synthetic, tmp_path: Path) -> None:
    def extend(topic: str, data: bytes) -> bytes:
        if topic != "/rig/description":
            return data
        desc = yaml.safe_load(deserialize_message(data, String).data)
        desc["parameters"]["flutter_margin"] = 2.0
        return bytes(serialize_message(String(data=yaml.safe_dump(desc))))

    bag = copy_bag(synthetic.bag, tmp_path / "extended", edit=extend)
    refused(
        shadow_cli([str(bag), "--out", str(tmp_path / "o")]),
        "/rig/description: unknown parameter 'flutter_margin'",
    )


def test_bad_arguments(tmp_path: Path) -> None:
    refused(shadow_cli(["--out", str(tmp_path / "o")]), "the following arguments are required")
    refused(shadow_cli([str(tmp_path), "--seed", "many", "--out", str(tmp_path / "o")]), "--seed")


def test_a_params_file_on_top_is_applied_and_named(synthetic: Synthetic, tmp_path: Path) -> None:
    """A good params file is taken (a quick check of the path the bad ones take)."""
    from rollwing_ros.shadow_replay import params as pm

    f = params_file(tmp_path / "p.yaml", {"friction": {"sliding_moment": 1e-4}, "seed": 3})
    values = pm.read_params_file(f)
    assert values == {"friction.sliding_moment": 1e-4, "seed": 3}
    setup = pm.setup(pm.Description(), values)
    assert setup.seed == 3 and setup.twin.friction.sliding_moment == 1e-4
    assert setup.sources == {"friction.sliding_moment": "params file", "seed": "params file"}
