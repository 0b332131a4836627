"""Helpers of the shadow replay tests: the synthetic run's settings, the command run in-process,
params files and edited copies of a bag."""

from __future__ import annotations

import contextlib
import io
import json
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rollwing_ros.aeroelastic.config import RigConfig
from rollwing_ros.bag.salvage import scan_bag
from rollwing_ros.bag.writer import BagWriter
from rollwing_ros.rig.twin_config import TwinConfig
from rollwing_ros.shadow import main
from rollwing_ros.shadow_replay import (
    Command,
    TwinRecord,
)

#: Up past reversal (about 25 m/s at r = 0, eta_te = 5 deg) and down again.
SPEEDS = (8.0, 14.0, 20.0, 23.0, 25.0, 27.0, 29.0, 27.0, 25.0, 20.0, 8.0)
DWELL = 2.5
SEED = 11
#: Kept short: R30A at 200 Hz, a tunnel that settles within a second.
VALUES = {"r30a.sample_rate": 200.0, "tunnel.max_rate": 20.0, "tunnel.time_constant": 0.2}


@dataclass
class Synthetic:
    bag: Path
    record: TwinRecord
    cfg: RigConfig
    twin: TwinConfig
    commands: list[Command]
    until: float


@dataclass
class Shadowed:
    code: int
    out: Path
    stdout: str
    stderr: str

    @property
    def result(self) -> dict[str, Any]:
        return json.loads((self.out / "shadow.json").read_text())


def shadow_cli(args: list[str]) -> Shadowed:
    """``python -m rollwing_ros.shadow ARGS`` in-process, with its stdout and stderr."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(args)
    where = Path(args[args.index("--out") + 1]) if "--out" in args else Path(args[0]) / "shadow"
    return Shadowed(code, where, out.getvalue(), err.getvalue())


def params_file(path: Path, values: dict[str, Any], key: str = "rollwing_sim") -> Path:
    import yaml

    path.write_text(yaml.safe_dump({key: {"ros__parameters": values}}))
    return path


def copy_bag(
    src: Path,
    dst: Path,
    drop: Iterable[str] = (),
    edit: Callable[[str, bytes], bytes | None] | None = None,
) -> Path:
    """A copy of ``src`` without the topics in ``drop``, each message through ``edit(topic,
    data)`` (None drops it)."""
    dropped = set(drop)
    with BagWriter(dst, chunk_size=4 << 20, max_chunk_duration=1e6) as w:
        infos: dict[str, Any] = {}
        for sc in scan_bag(src):
            for m in sc.messages:
                ch = sc.channels[m.channel_id]
                if ch.topic in dropped:
                    continue
                data = edit(ch.topic, m.data) if edit is not None else m.data
                if data is None:
                    continue
                if ch.topic not in infos:
                    import yaml

                    schema = sc.schemas[ch.schema_id]
                    qos = yaml.safe_load(ch.metadata["offered_qos_profiles"])
                    infos[ch.topic] = w.add_topic(ch.topic, schema.name, qos)
                w.write(infos[ch.topic], data, m.log_time, m.publish_time)
    return dst
