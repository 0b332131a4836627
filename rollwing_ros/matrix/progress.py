"""One progress line for a whole campaign: runs done, failed, running (with their points, read
from each run's log), waiting, and an estimate of the time left."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from rollwing_ros.matrix.runner import points_done
from rollwing_ros.sweep.progress import duration_text

WAITING, RUNNING, DONE, FAILED = "waiting", "running", "done", "failed"


@dataclass
class CampaignProgress:
    """The state of every run by name; ``logs``: where a running run's log is, if readable."""

    names: list[str]
    state: dict[str, str] = field(default_factory=dict)
    started: dict[str, float] = field(default_factory=dict)
    wall: dict[str, float] = field(default_factory=dict)
    logs: dict[str, Path] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for n in self.names:
            self.state.setdefault(n, WAITING)

    def start(self, name: str, now: float, log: Path | None = None) -> None:
        self.state[name], self.started[name] = RUNNING, now
        if log is not None:
            self.logs[name] = log

    def end(self, name: str, ok: bool, now: float) -> None:
        self.state[name] = DONE if ok else FAILED
        self.wall[name] = now - self.started.get(name, now)

    def count(self, state: str) -> int:
        return sum(1 for s in self.state.values() if s == state)

    def time_left(self, now: float, workers: int) -> float | None:
        """The mean wall time of the finished runs times the runs left per worker."""
        if not self.wall:
            return None
        mean = sum(self.wall.values()) / len(self.wall)
        running = [now - self.started[n] for n, s in self.state.items() if s == RUNNING]
        left = self.count(WAITING) * mean + sum(max(mean - t, 0.0) for t in running)
        return left / max(workers, 1)

    def text(self, now: float, workers: int) -> str:
        n = len(self.names)
        parts = [f"{self.count(DONE) + self.count(FAILED)}/{n} runs done"]
        if self.count(FAILED):
            parts[0] += f" ({self.count(FAILED)} failed)"
        running = []
        for name, s in self.state.items():
            if s != RUNNING:
                continue
            pts = points_done(self.logs[name]) if name in self.logs else None
            running.append(f"{name} {pts[0]}/{pts[1]}" if pts else name)
        if running:
            parts.append("running " + ", ".join(running))
        if self.count(WAITING):
            parts.append(f"{self.count(WAITING)} waiting")
        left = self.time_left(now, workers)
        if left is not None and self.count(WAITING) + self.count(RUNNING):
            parts.append(f"about {duration_text(left)} left")
        return "; ".join(parts)
