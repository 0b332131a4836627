"""The package's plan, checked: each library imports only the libraries inside it, the physics
core and the rig never import rclpy, and every module at the top level is a thin command."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "rollwing_ros"

#: Inside out; a library may import itself and those before it.
LAYERS = (
    "config",
    "aero",
    "aeroelastic",
    "rig",
    "control",
    "sweep",
    "interfaces",
    "bag",
    "analysis",
    "calibration",
    "validation",
    "matrix",
    "ros",
    "shadow_replay",
    "shadow_live",
)
NO_RCLPY = LAYERS[: LAYERS.index("ros")]


def imports(path: Path) -> set[str]:
    """Every module name imported by ``path`` (absolute imports; the package is absolute-only)."""
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module)
    return out


def library_of(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if parts[0] == "rollwing_ros" and len(parts) > 1 else None


@pytest.mark.parametrize("layer", LAYERS)
def test_a_library_imports_only_what_is_inside_it(layer: str) -> None:
    allowed = set(LAYERS[: LAYERS.index(layer) + 1])
    for f in (PKG / layer).rglob("*.py"):
        used = {library_of(m) for m in imports(f)} - {None}
        assert used <= allowed, f"{f.relative_to(PKG)} imports {sorted(used - allowed)}"


@pytest.mark.parametrize("layer", NO_RCLPY)
def test_no_rclpy_below_the_ros_adapters(layer: str) -> None:
    for f in (PKG / layer).rglob("*.py"):
        assert not {m for m in imports(f) if m.split(".")[0] == "rclpy"}, f


def test_top_level_modules_are_commands() -> None:
    """Every module at the top is a command, and so is a library's ``__main__.py``
    (``python -m rollwing_ros.bag``)."""
    for f in [*PKG.glob("*.py"), *PKG.glob("*/__main__.py")]:
        if f.name == "__init__.py":
            continue
        text = f.read_text()
        assert 'if __name__ == "__main__":' in text, f.name
        assert len(text.splitlines()) < 120, f"{f.name} is a library, not a thin command"
        assert not {library_of(m) for m in imports(f)} & {"aero", "aeroelastic", "rig"}, f.name


def test_every_folder_is_a_documented_package() -> None:
    for d in PKG.iterdir():
        if d.is_dir() and d.name != "__pycache__" and any(d.glob("*.py")):
            init = d / "__init__.py"
            assert init.exists() and ast.get_docstring(ast.parse(init.read_text())), d.name
            assert d.name in LAYERS, f"{d.name} is not placed in LAYERS"


def test_the_bag_tools_start_without_the_rig_model() -> None:
    """The bag tools read the twin's state columns by the fields of interfaces/rig_states.py,
    which must not pull in the rig's model (numba, scipy: seconds of start-up for a bag tool)."""
    import subprocess
    import sys

    code = (
        "import sys, rollwing_ros.bag.__main__, rollwing_ros.bag.columns; print(sorted(m for m in "
        "sys.modules if m.split('.')[0] in ('numba', 'scipy', 'matplotlib')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]", out.stdout


def test_the_sweep_controller_starts_without_the_compiler() -> None:
    """The sweep node reads the rig's configuration (its plan checks) but runs no kernel: it must
    not load numba (half a second of its start-up, on the experiment's critical path). The
    parameters live apart from the compiled laws (rig/r30a_model.py, rig/tunnel_law.py)."""
    import subprocess
    import sys

    code = "import sys, rollwing_ros.ros.nodes.sweep_node; print(sorted(m for m in sys.modules if m.split('.')[0] in ('numba', 'scipy', 'matplotlib')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]", out.stdout


#: Inside ros/, inside out: the plumbing imports no node and no job, a node no job.
ROS_FOLDERS = ("plumbing", "nodes", "jobs")


@pytest.mark.parametrize("folder", ROS_FOLDERS)
def test_ros_plumbing_nodes_and_jobs_import_inwards_only(folder: str) -> None:
    allowed = set(ROS_FOLDERS[: ROS_FOLDERS.index(folder) + 1])
    for f in (PKG / "ros" / folder).rglob("*.py"):
        used = {
            m.split(".")[2]
            for m in imports(f)
            if m.startswith("rollwing_ros.ros.") and len(m.split(".")) > 2
        }
        assert used <= allowed, f"{f.relative_to(PKG)} imports ros/{sorted(used - allowed)}"
    assert not [p.name for p in (PKG / "ros").glob("*.py") if p.name != "__init__.py"], (
        "ros/ holds only its folders: plumbing, nodes and jobs"
    )
