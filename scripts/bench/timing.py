"""The benchmarks' one timing helper: wall-clock durations with ``time.perf_counter``, their median
and spread, the two ways the benchmarks write them, and their ``== ...`` figure lines.

    ts = measure(fn, repeats=5, warmup=1)     # Stats of 5 durations (s); ts.result = fn's last result
    print(f"  assemble  {ts.summary()}")      # median   36.65 ms  [23.79 ms - 86.57 ms]  n=20
    print(ts.scaled(1e3).spread(" ms"))       # median 0.453 ms (min 0.44, max 0.791, n = 15)
    median_time(fn, 5)                        # the median alone, in s
    with Timer() as t: ...                    # one timed block: t.seconds (t.lap() for phases)
    batch_means(step, batches=7, per_batch=2000)   # mean time per call of each batch
    figure("end to end: ...")                 # prints "== end to end: ..."

Imports nothing but the standard library, so a benchmark can import it before it sets the
BLAS thread variables and imports numpy. Not a test; figures are for reading, not asserting.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

clock = time.perf_counter


def fmt_t(s: float) -> str:
    """A duration in seconds with a sensible unit, right-aligned (``   36.65 ms``)."""
    if s < 1e-3:
        return f"{s * 1e6:8.1f} us"
    if s < 1.0:
        return f"{s * 1e3:8.2f} ms"
    return f"{s:8.3f} s "


def percentile(samples: Iterable[float], q: float) -> float:
    """The ``q`` th percentile, interpolated linearly (as numpy.percentile's default)."""
    a = sorted(samples)
    if not a:
        return math.nan
    pos = (len(a) - 1) * q / 100.0
    lo = math.floor(pos)
    hi = min(lo + 1, len(a) - 1)
    return a[lo] + (a[hi] - a[lo]) * (pos - lo)


@dataclass
class Stats:
    """Repeated figures (durations in s unless scaled): median, min, max, percentiles."""

    samples: list[float]
    result: Any = field(default=None, repr=False)

    @property
    def n(self) -> int:
        return len(self.samples)

    @property
    def median(self) -> float:
        return statistics.median(self.samples) if self.samples else math.nan

    @property
    def min(self) -> float:
        return min(self.samples, default=math.nan)

    @property
    def max(self) -> float:
        return max(self.samples, default=math.nan)

    def percentile(self, q: float) -> float:
        return percentile(self.samples, q)

    def scaled(self, factor: float) -> Stats:
        """The same figures times ``factor`` (1e3 for ms, 1 / steps for a time per step, ...)."""
        return Stats([x * factor for x in self.samples], self.result)

    def range(self) -> str:
        """``[min - max]`` of durations, each with its unit."""
        return f"[{fmt_t(self.min).strip()} - {fmt_t(self.max).strip()}]"

    def summary(self) -> str:
        """Durations as ``median   36.65 ms  [23.79 ms - 86.57 ms]  n=20``."""
        return f"median {fmt_t(self.median)}  {self.range()}  n={self.n}"

    def spread(self, unit: str = "", spec: str = ".3g", n: bool = True, note: str = "") -> str:
        """Any figure as ``median 0.453 ms (min 0.44, max 0.791, n = 15)``: ``unit`` follows the
        median as written (include its leading space), ``spec`` formats the numbers, ``note``
        closes the parenthesis after a semicolon."""
        inside = f"min {self.min:{spec}}, max {self.max:{spec}}"
        if n:
            inside += f", n = {self.n}"
        if note:
            inside += f"; {note}"
        return f"median {self.median:{spec}}{unit} ({inside})"


def measure(fn: Callable[[], Any], repeats: int, warmup: int = 0) -> Stats:
    """Calls ``fn`` ``warmup`` times untimed, then times ``repeats`` calls; the Stats of the
    durations (s) carry the last call's result in ``.result``."""
    out: Any = None
    for _ in range(warmup):
        out = fn()
    ts: list[float] = []
    for _ in range(repeats):
        t0 = clock()
        out = fn()
        ts.append(clock() - t0)
    return Stats(ts, out)


def median_time(fn: Callable[[], Any], repeats: int, warmup: int = 0) -> float:
    """The median duration (s) of ``repeats`` calls of ``fn`` after ``warmup`` untimed ones."""
    return measure(fn, repeats, warmup).median


def batch_means(
    fn: Callable[[], Any], batches: int, per_batch: int, calls: list[float] | None = None
) -> Stats:
    """Mean duration per call (s) of each of ``batches`` runs of ``per_batch`` calls of ``fn``,
    for a call too short to time alone. If ``calls`` is a list, each call's own duration is
    appended to it too (one clock read per call, which the means then include)."""
    means: list[float] = []
    for _ in range(batches):
        tb = clock()
        if calls is None:
            for _ in range(per_batch):
                fn()
        else:
            for _ in range(per_batch):
                t0 = clock()
                fn()
                calls.append(clock() - t0)
        means.append((clock() - tb) / per_batch)
    return Stats(means)


class Timer:
    """Times one block: ``with Timer() as t: ...`` then ``t.seconds``; ``t.lap()`` is the time
    since the previous lap (or the start), for the phases of a block; ``t.elapsed()`` so far."""

    def __init__(self) -> None:
        self.start = clock()
        self._last = self.start
        self.seconds = math.nan

    def lap(self) -> float:
        now = clock()
        dt, self._last = now - self._last, now
        return dt

    def elapsed(self) -> float:
        return clock() - self.start

    def __enter__(self) -> Timer:
        self.start = self._last = clock()
        return self

    def __exit__(self, *exc: object) -> None:
        self.seconds = clock() - self.start


def figure(text: str, blank: bool = False) -> None:
    """Prints one figure line, or the title of a block of them: ``== text`` (after an empty line
    if ``blank``). Each benchmark's committed output in docs/benchmarks/ is made of these."""
    print(("\n" if blank else "") + f"== {text}")
