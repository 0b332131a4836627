"""The analysis imported while a run records (rollwing_ros.analysis.preload), not before the
experiment starts its processes."""

from __future__ import annotations

import subprocess
import sys


def _run(code: str) -> str:
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "Traceback" not in out.stderr, out.stderr
    return out.stdout.strip()


def test_the_experiment_command_starts_without_the_analysis_or_the_compiler() -> None:
    """``python -m rollwing_ros.experiment`` launches the twin before it imports the comparison
    (scipy, the model's curves), the plotting library or numba: their import would delay the
    twin's start by seconds."""
    code = (
        "import sys, rollwing_ros.experiment; print(sorted({m.split('.')[0] for m in sys.modules "
        "if m.split('.')[0] in ('numba', 'scipy', 'matplotlib', 'foxglove')} | {m for m in "
        "sys.modules if m.startswith('rollwing_ros.analysis.') and m != "
        "'rollwing_ros.analysis.preload'}))"
    )
    assert _run(code) == "[]"


def test_preload_imports_in_a_thread_and_leaves_a_failure_to_the_user() -> None:
    code = (
        "import sys\n"
        "from rollwing_ros.analysis.preload import ANALYSIS, preload\n"
        "assert 'rollwing_ros.analysis.report' not in sys.modules\n"
        "t = preload(*ANALYSIS, plotting=True); t.join(120)\n"
        "import matplotlib\n"
        "print(all(m in sys.modules for m in ANALYSIS), matplotlib.get_backend().lower())\n"
        "t = preload('no_such_module_anywhere', 'json'); t.join(10)\n"
        "print(t.is_alive())\n"
    )
    assert _run(code).splitlines() == ["True agg", "False"]
