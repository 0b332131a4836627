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


def _import(modules: tuple[str, ...]) -> None:
    for name in modules:
        try:
            if name == "matplotlib.pyplot":
                import matplotlib

                matplotlib.use("Agg")
            importlib.import_module(name)
        except Exception:  # (the user of the module reports it with its own error)
            return


def preload(*modules: str) -> threading.Thread:
    """Import ``modules`` in this order in a daemon thread (started); returns it."""
    thread = threading.Thread(target=_import, args=(modules,), name="preload", daemon=True)
    thread.start()
    return thread
