"""Importing the analysis while a run records, so that the comparison after it does not wait.

The comparison's modules (rollwing_ros.analysis.report and the model curves under it: scipy, the
rig's model) take about 1.9 s of CPU to import and the plotting library about 1.8 s more; a
command that imported them before it started its processes would start the twin that much later.
:func:`preload` imports modules in a daemon thread instead: the experiment starts one for the
analysis once its processes are launched (the start-up waits on DDS discovery and leaves CPU
spare) and one for matplotlib once the twin runs free. An import the caller makes later waits for
the thread's import of the same module and then costs nothing. A module that fails to import is
left to fail where it is used, with its own error.
"""

from __future__ import annotations

import importlib
import threading

#: The comparison after a run (rollwing_ros.analysis.report and what it imports).
ANALYSIS = ("rollwing_ros.analysis.report", "rollwing_ros.validation.paper")


def load_plotting() -> None:
    """matplotlib with its file backend (Agg; no display needed), pyplot imported."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot


def _import(modules: tuple[str, ...], plotting: bool) -> None:
    try:
        for name in modules:
            importlib.import_module(name)
        if plotting:
            load_plotting()
    except Exception:  # (the user of the module reports it with its own error)
        return


def preload(*modules: str, plotting: bool = False) -> threading.Thread:
    """Import ``modules`` in this order, then (``plotting``) the plotting library, in a daemon
    thread (started); returns it."""
    thread = threading.Thread(target=_import, args=(modules, plotting), name="preload", daemon=True)
    thread.start()
    return thread
