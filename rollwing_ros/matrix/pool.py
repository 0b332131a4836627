"""Many runs at once: on this machine, up to ``workers`` at a time, or as tasks on a Dask
distributed cluster (``--scheduler ADDRESS``), each run on its own ROS domain.

Locally each run is a process tree of its own (rollwing_ros.matrix.runner), started from a
thread of a pool. ``workers`` bounds the runs recording at once: a run whose log says its
recording is over (it draws its comparison, a few seconds of one core) no longer counts, so the
next run starts up beside it. On a cluster each run is a task that starts the same process tree
on its worker, so a worker needs this package installed (and its interfaces built) and runs one
task at a time (a run takes two cores: give workers one thread each). Bags stay where each worker
wrote them (the same --out path on the worker's machine); the results come back to the client,
which writes the summary. A run that fails is reported with its cause; the others go on.

Domains: run k of a campaign gets ROS domain A + (base + k) mod (B - A + 1) of the range A-B
(``--domains A-B``, else ROLLWING_DOMAINS, else 1-100), ``base`` drawn once per campaign, so that
concurrent runs of a campaign never share one (the campaign refuses a range smaller than the runs
it starts at once);
discovery is limited to the local host (rollwing_ros.ros.plumbing.launch), so runs on different machines
cannot meet either.
"""

from __future__ import annotations

import os
import random
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from pathlib import Path
from typing import Any

from rollwing_ros.matrix.progress import CampaignProgress
from rollwing_ros.matrix.runner import recorded, run_experiment
from rollwing_ros.matrix.spec import Matrix, Run

#: Seconds to wait for a Dask scheduler to answer.
CONNECT_TIMEOUT = 5.0
#: Seconds between two progress lines.
PROGRESS_PERIOD = 0.5


class ClusterError(RuntimeError):
    """The Dask scheduler cannot be used (dask.distributed missing, or no scheduler there)."""


def default_workers() -> int:
    """What the cores allow: a run keeps about two busy (the twin, the recorder, the sweep)."""
    return max(1, (os.cpu_count() or 2) // 2)


def domains(n: int, base: int | None = None, span: tuple[int, int] | None = None) -> list[int]:
    """The ROS domains of ``n`` runs: consecutive ids of ``span`` (the campaign's ``--domains
    A-B``, else ROLLWING_DOMAINS; default 1-100) from a random ``base``, wrapping (the module
    docstring)."""
    lo, hi = span or (1, 100)
    size = hi - lo + 1
    base = random.randrange(size) if base is None else base
    return [lo + (base + k) % size for k in range(n)]


def check_domains(span: tuple[int, int], at_once: int) -> None:
    """ValueError unless the domain range ``span`` has a domain for each of ``at_once`` runs."""
    if span[1] - span[0] + 1 < at_once:
        raise ValueError(
            f"domains {span[0]}-{span[1]}: {span[1] - span[0] + 1} for {at_once} runs at once "
            "(each run needs a domain of its own)"
        )


def run_local(
    matrix: Matrix,
    out: Path,
    workers: int,
    timeout: float,
    show: Callable[[CampaignProgress, float], None] | None = None,
    span: tuple[int, int] | None = None,
) -> list[dict[str, Any]]:
    """Every run of ``matrix``, ``workers`` at a time, on domains of ``span``; the results in the
    matrix's order."""
    runs = list(matrix.runs)
    progress = CampaignProgress([r.name for r in runs])
    results: dict[str, dict[str, Any]] = {}
    doms = dict(zip((r.name for r in runs), domains(len(runs), span=span), strict=True))
    with ThreadPoolExecutor(max_workers=max(1, len(runs))) as pool:
        pending: dict[Any, Run] = {}
        queue = list(runs)

        def recording() -> int:
            return sum(not recorded(out / f"{r.name}.log") for r in pending.values())

        def submit() -> None:
            while queue and recording() < workers:
                r = queue.pop(0)
                (out / f"{r.name}.log").unlink(missing_ok=True)  # (an older campaign's)
                progress.start(r.name, time.monotonic(), out / f"{r.name}.log")
                f = pool.submit(
                    run_experiment, r.name, r.experiment_args(), str(out), doms[r.name], timeout
                )
                pending[f] = r

        submit()
        while pending:
            done, _ = wait(list(pending), timeout=PROGRESS_PERIOD, return_when=FIRST_COMPLETED)
            for f in done:
                r = pending.pop(f)
                res = f.result()
                results[r.name] = res
                progress.end(r.name, res["ok"], time.monotonic())
            submit()
            if show is not None:
                show(progress, time.monotonic())
    return [results[r.name] for r in runs]


def run_cluster(
    matrix: Matrix,
    out: Path,
    address: Any,
    timeout: float,
    show: Callable[[CampaignProgress, float], None] | None = None,
    span: tuple[int, int] | None = None,
) -> list[dict[str, Any]]:
    """Every run of ``matrix`` as a task on the Dask cluster at ``address`` (a scheduler address
    such as ``tcp://host:8786``, or a cluster object)."""
    try:
        from distributed import Client
    except ImportError as err:
        raise ClusterError(
            "--scheduler needs dask.distributed: pip install 'rollwing_ros[cluster]'"
        ) from err
    try:
        client = Client(address, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError, ValueError) as err:
        raise ClusterError(f"no Dask scheduler at {address}: {err}") from err
    runs = list(matrix.runs)
    progress = CampaignProgress([r.name for r in runs])
    results: dict[str, dict[str, Any]] = {}
    try:
        nworkers = max(1, len(client.scheduler_info().get("workers", {})))
        futures = {}
        for r, dom in zip(runs, domains(len(runs), span=span), strict=True):
            f = client.submit(
                run_experiment,
                r.name,
                r.experiment_args(),
                str(out),
                dom,
                timeout,
                key=f"rollwing-run-{matrix.name}-{r.name}-{dom}",
                pure=False,
            )
            futures[f.key] = (f, r)
        while len(results) < len(runs):
            now = time.monotonic()
            for f, r in futures.values():
                if r.name in results:
                    continue
                status = f.status
                if status == "pending" and progress.state[r.name] == "waiting":
                    # (the scheduler does not say when a task starts; one per worker runs)
                    if progress.count("running") < nworkers:
                        progress.start(r.name, now)
                elif status == "finished":
                    results[r.name] = f.result()
                    progress.start(r.name, progress.started.get(r.name, now))
                    progress.end(r.name, results[r.name]["ok"], now)
                elif status in ("error", "cancelled", "lost"):
                    why = repr(f.exception()) if status == "error" else f"task {status}"
                    results[r.name] = {
                        "name": r.name,
                        "ok": False,
                        "exit_code": None,
                        "cause": f"the Dask task failed: {why}",
                        "wall_s": now - progress.started.get(r.name, now),
                        "started": time.time(),
                        "ended": time.time(),
                        "bag": str(out / r.name),
                        "log": "",
                        "comparison": None,
                        "host": "",
                    }
                    progress.end(r.name, False, now)
            if show is not None:
                show(progress, now)
            if len(results) < len(runs):
                time.sleep(PROGRESS_PERIOD)
    finally:
        client.close()
    return [results[r.name] for r in runs]
