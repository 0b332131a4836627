"""``pip install .`` of a copy of the sources into an empty venv, plus the interface build, in a
background thread (tests/test_install.py uses it; tests/conftest.py starts it as soon as the
session has collected that test, so the two minutes of installing overlap the pure tests).

Nothing of the test's own venv is visible to the installation or to what runs from it: no
LD_LIBRARY_PATH or bootstrap guard set by its ROS wheels, its bin not on PATH.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
#: What a checkout of the project holds that an install needs (the sources, not the venv or bags).
SOURCES = ("pyproject.toml", "README.md", "rollwing_ros", "msgs_spec", "scripts")


def clean_env(venv: Path) -> dict[str, str]:
    """The environment of a fresh shell with ``venv``'s bin first on PATH."""
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("LD_LIBRARY_PATH", "_ROS_WHEELS_BOOTSTRAP_COMPLETE", "VIRTUAL_ENV")
        and not k.startswith(("AMENT_", "PYTHON", "ROS_"))
    }
    ours = str(Path(sys.prefix) / "bin")
    env["PATH"] = os.pathsep.join(
        [str(venv / "bin"), *(p for p in env.get("PATH", "").split(os.pathsep) if p != ours)]
    )
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    return env


#: The file under an installation's root that says it has ended: empty, or why it failed.
STATUS = "status"


@dataclass
class Installation:
    """The venv under ``root`` once :meth:`wait` returns; ``failure`` says why it is not there.

    ``elsewhere``: another process installs into ``root`` (pytest-xdist's controller, for the
    worker that runs the install test, tests/conftest.py); :meth:`wait` waits for its STATUS."""

    root: Path = field(default_factory=lambda: Path(tempfile.mkdtemp(prefix="rollwing_install_")))
    failure: str = ""
    elsewhere: bool = False
    _thread: threading.Thread | None = None

    @property
    def venv(self) -> Path:
        return self.root / "venv"

    @property
    def env(self) -> dict[str, str]:
        return clean_env(self.venv)

    def start(self) -> Installation:
        if self._thread is None:
            self._thread = threading.Thread(target=self._install, daemon=True)
            self._thread.start()
        return self

    def wait(self, timeout: float = 1800.0) -> Installation:
        if self.elsewhere:
            status = self.root / STATUS
            end = time.monotonic() + timeout
            while not status.exists() and time.monotonic() < end:
                time.sleep(0.5)
            self.failure = (
                status.read_text() if status.exists() else f"not installed after {timeout:.0f} s"
            )
            return self
        self.start()
        assert self._thread is not None
        self._thread.join(timeout)
        if self._thread.is_alive():
            self.failure = self.failure or f"not installed after {timeout:.0f} s"
        return self

    def remove(self) -> None:
        if self.elsewhere:
            return  # the process that installs removes it
        if self._thread is None or not self._thread.is_alive():
            shutil.rmtree(self.root, ignore_errors=True)

    def _install(self) -> None:
        try:
            self._steps()
        finally:
            (self.root / STATUS).write_text(self.failure)

    def _steps(self) -> None:
        src = self.root / "src"
        src.mkdir()
        for name in SOURCES:
            s = REPO / name
            if s.is_dir():
                ignore = shutil.ignore_patterns("__pycache__", "*.egg-info")
                shutil.copytree(s, src / name, ignore=ignore)
            else:
                shutil.copy2(s, src / name)
        py = str(self.venv / "bin" / "python")
        steps = [
            [sys._base_executable, "-m", "venv", str(self.venv)],  # type: ignore[attr-defined]
            [py, "-m", "pip", "install", "--quiet", "--no-compile", str(src)],
            ["bash", str(src / "scripts" / "build_msgs.sh")],
        ]
        env = {**self.env, "ROLLWING_VENV": str(self.venv)}
        for cmd in steps:
            p = subprocess.run(
                cmd, env=env, cwd=self.root, capture_output=True, text=True, check=False
            )
            if p.returncode != 0:
                self.failure = f"{' '.join(cmd)} exited {p.returncode}:\n{p.stderr[-3000:]}"
                return
