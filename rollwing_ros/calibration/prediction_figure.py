"""The prediction figure of a calibration fitted on some runs and tried on the others, in the
manner of the paper's Figs. 10, 12 and 14: one panel per run, roll rate p (rad/s, paper sign)
against U (m/s).

Each panel shows the model's median roll rate along the run's sweep path (rising solid, falling
dashed) with its 95 % band shaded; the speeds the paper's experiment prints as markers on p = 0
with horizontal error bars of +-1.96 sigma (start: right-pointing, stop: left-pointing, as in
rollwing_ros.analysis.figure; rising blue, falling red); under each, the model's 95 % interval
for that event as a thin bar ("not predicted" where the model has no such event); the twin's own
start, stop and band speeds (the stick model at the posterior medians) as grey dotted lines and strips along the top; the
test conditions. A run the fit saw is titled "fitted", the others "held out (prediction)" on a
tinted panel.

Input: the summary of ``python -m rollwing_ros.calibrate --fit-runs``: ``summary["fit_runs"]``,
``summary["prediction"]`` (one entry per measured event: run, event, kind, branch, measured, sigma,
predicted, low, high, held_out) and ``summary["curves"]`` (one per run: run, fitted, eta_te rad,
gearing_ratio, spring_locked, airspeed, branch 0/1, rate, rate_low, rate_high, twin_events).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rollwing_ros.analysis.figure import START_MARK, STOP_MARK, below, speed_marks

#: The 95 % two-sided normal quantile: a measured speed's error bar is +-Z95 sigma.
Z95 = 1.96
BRANCHES = ((0, "rising", "-", "C0"), (1, "falling", "--", "C3"))
KIND_MARKER = {"start": START_MARK, "stop": STOP_MARK}
ARRAYS = ("airspeed", "branch", "rate", "rate_low", "rate_high")
HELD_OUT_FACE = "#fbf6ea"


def _array(curve: dict[str, Any], key: str, run: str) -> NDArray[np.float64]:
    """One of a curve's arrays as floats (a JSON null is NaN); ValueError naming the run."""
    if key not in curve:
        raise ValueError(f"prediction figure: curve of {run!r} has no {key!r}")
    raw = curve[key]
    if not isinstance(raw, list | tuple | np.ndarray):
        raise ValueError(f"prediction figure: curve of {run!r}: {key} must be a list of numbers")
    try:
        return np.array([math.nan if v is None else float(v) for v in raw], dtype=float)
    except (TypeError, ValueError) as err:
        raise ValueError(
            f"prediction figure: curve of {run!r}: {key} holds a value that is not a number ({err})"
        ) from err


def curve_arrays(curve: dict[str, Any]) -> dict[str, NDArray[np.float64]]:
    """A curve's arrays, checked: all present, none empty, all the same length, branch 0 or 1."""
    run = str(curve.get("run", "?"))
    arrays = {k: _array(curve, k, run) for k in ARRAYS}
    n = arrays["airspeed"].size
    if n == 0:
        raise ValueError(f"prediction figure: curve of {run!r} is empty (no airspeed values)")
    wrong = {k: a.size for k, a in arrays.items() if a.size != n}
    if wrong:
        sizes = ", ".join(f"{k} {m}" for k, m in wrong.items())
        raise ValueError(
            f"prediction figure: curve of {run!r}: arrays of different lengths "
            f"(airspeed {n}, {sizes}); each needs one value per point of the sweep path"
        )
    if not np.all(np.isin(arrays["branch"], (0.0, 1.0))):
        raise ValueError(
            f"prediction figure: curve of {run!r}: branch must be 0 (rising) or 1 (falling) "
            "at every point"
        )
    return arrays


def _event(e: dict[str, Any], runs: set[str]) -> dict[str, Any]:
    """A prediction entry, checked: its run has a curve, its speeds are numbers (or None)."""
    run = e.get("run")
    if run not in runs:
        raise ValueError(f"prediction figure: an event of run {run!r}, which has no curve")
    what = f"prediction figure: {run}, {e.get('event', '?')}"
    if e.get("kind") not in KIND_MARKER or e.get("branch") not in ("rising", "falling"):
        raise ValueError(
            f"{what}: kind must be start or stop and branch rising or falling "
            f"(got {e.get('kind')!r}, {e.get('branch')!r})"
        )
    out = dict(e)
    for key in ("measured", "sigma", "predicted", "low", "high"):
        v = e.get(key)
        required = key in ("measured", "sigma")
        if v is None and not required:
            continue
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise ValueError(f"{what}: {key} must be a finite number (got {v!r})")
        out[key] = float(v)
    return out


def conditions(curve: dict[str, Any]) -> str:
    """The test conditions of a run as the panel states them."""
    te = curve.get("eta_te")
    te_s = "?" if te is None else f"{math.degrees(float(te)):.1f} deg"
    r = curve.get("gearing_ratio")
    r_s = "?" if r is None else f"{float(r):g}"
    locked = curve.get("spring_locked")
    spring = "?" if locked is None else ("rigid spring" if locked else "flexible spring")
    return f"eta_te = {te_s}, r = {r_s}, {spring}"


def _speed(v: Any) -> str:
    return f"{v:.1f}"


def twin_text(events: dict[str, Any] | None) -> str:
    """The calibrated model's own speeds, what the panel writes of them; "" if there are none."""
    events = events or {}
    parts = []
    for key, what in (("start", "start"), ("stop", "stop")):
        if events.get(key) is not None:
            parts.append(f"{what} {_speed(events[key])}")
    for key, what in (("band_rising", "band rising"), ("band_falling", "band falling")):
        band = events.get(key)
        if band and all(v is not None for v in band):
            parts.append(f"{what} {_speed(band[0])}-{_speed(band[1])}")
    return "calibrated model (median parameters): " + ", ".join(parts) + " m/s" if parts else ""


def _draw_twin(ax: Any, events: dict[str, Any] | None) -> None:
    """The twin's start and stop as grey dotted lines, its bands as grey spans along the top."""
    from matplotlib.transforms import blended_transform_factory

    events = events or {}
    top = blended_transform_factory(ax.transData, ax.transAxes)
    for key in ("start", "stop"):
        if events.get(key) is not None:
            ax.axvline(events[key], color="0.45", ls=":", lw=0.9)
    for key, (y0, y1), shade in (
        ("band_rising", (0.955, 0.985), "0.35"),
        ("band_falling", (0.915, 0.945), "0.65"),
    ):
        band = events.get(key)
        if band and all(v is not None for v in band):
            ax.fill_between(band, [y0, y0], [y1, y1], transform=top, color=shade, lw=0)
            what = key.replace("band_", "twin band, ")
            ax.text(band[0], y0, f"{what} ", transform=top, ha="right", fontsize=5, color="0.3")


def _draw_curve(ax: Any, arrays: dict[str, NDArray[np.float64]]) -> None:
    u = arrays["airspeed"]
    for code, _name, style, color in BRANCHES:
        on = arrays["branch"] == code
        if not on.any():
            continue
        ax.fill_between(
            u[on], arrays["rate_low"][on], arrays["rate_high"][on], color=color, alpha=0.18, lw=0
        )
        ax.plot(u[on], arrays["rate"][on], style, color=color, lw=1.1)


def _draw_events(ax: Any, events: list[dict[str, Any]]) -> None:
    """Measured speeds on p = 0 (+-1.96 sigma); the model's 95 % interval a little below each,
    its median a tick; an event the model does not have is marked "not predicted" in its place."""
    for e in events:
        color = "C0" if e["branch"] == "rising" else "C3"
        offset = -5.0 if e["branch"] == "rising" else -9.0
        marker = KIND_MARKER[e["kind"]]
        speed_marks(ax, [e["measured"]], Z95 * e["sigma"], fmt=marker, color=color, ms=5)
        if e.get("low") is not None and e.get("high") is not None:
            speed_marks(ax, [e["low"], e["high"]], None, offset, fmt="-", color=color, lw=0.8)
        if e.get("predicted") is not None:
            speed_marks(ax, [e["predicted"]], None, offset, fmt="|", color=color, ms=5, mew=1)
        else:
            ax.annotate(
                f"not predicted ({e['kind']})",
                (e["measured"], 0.0),
                xytext=(0, offset - 5),
                textcoords="offset points",
                ha="center",
                fontsize=5,
                color=color,
            )


def _legend(ax: Any) -> None:
    """Proxies: what each kind of mark is, once for the figure."""
    for _code, name, style, color in BRANCHES:
        ax.plot([], [], style, color=color, lw=1.1, label=f"model median, {name}")
    ax.fill_between([], [], [], color="0.5", alpha=0.25, lw=0, label="model's 95 % band")
    for kind, mark in KIND_MARKER.items():
        ax.plot([], [], mark, color="k", ms=5, label=f"measured {kind} (printed, ±1.96 σ)")
    ax.plot([], [], "-|", color="k", lw=0.8, label="model's 95 % interval of that event (| median)")
    ax.plot(
        [], [], ":", color="0.45", lw=0.9, label="calibrated model (median parameters): start, stop"
    )
    ax.fill_between(
        [],
        [],
        [],
        color="0.5",
        lw=0,
        label="calibrated model (median parameters): bands (top strips)",
    )
    below(ax, -0.3, ncol=3)


def prediction_figure(summary: dict[str, Any], path: Path) -> list[Path]:
    """One panel per run of ``summary["curves"]`` (see the module's docstring for the layout);
    writes ``path`` as .png and .svg and returns the two paths.

    Raises ValueError, naming the run and the field, for a summary without curves, a curve with
    an empty array or arrays of different lengths, or an event that is not a start or stop of a
    run with a curve. None (JSON null) is allowed for a missing prediction, a missing twin event
    and within the rate arrays (no model value there).
    """
    curves = summary.get("curves")
    if not isinstance(curves, list) or not curves:
        raise ValueError("prediction figure: the summary has no curves (nothing to draw)")
    checked = [(c, curve_arrays(c)) for c in curves]
    names = {str(c.get("run", "?")) for c in curves}
    events = [_event(e, names) for e in summary.get("prediction") or []]
    fit_runs = set(summary.get("fit_runs") or [])

    from rollwing_ros.analysis.preload import load_plotting

    load_plotting()
    import matplotlib.pyplot as plt

    n = len(checked)
    fig, axes = plt.subplots(n, 1, figsize=(7.5, 2.9 * n), squeeze=False)
    for ax, (curve, arrays) in zip(axes[:, 0], checked, strict=True):
        run = str(curve.get("run", "?"))
        fitted = bool(curve.get("fitted", run in fit_runs))
        if not fitted:
            ax.set_facecolor(HELD_OUT_FACE)
        _draw_curve(ax, arrays)
        _draw_twin(ax, curve.get("twin_events"))
        _draw_events(ax, [e for e in events if e["run"] == run])
        ax.axhline(0.0, color="k", lw=0.5)
        what = "fitted" if fitted else "held out (prediction)"
        ax.set_title(f"{run}: {what}", fontsize=8, loc="left", fontweight="bold")
        ax.set_title(conditions(curve), fontsize=7, loc="right")
        twin = twin_text(curve.get("twin_events"))
        if twin:
            ax.text(0.99, 0.04, twin, transform=ax.transAxes, ha="right", fontsize=6, color="0.3")
        ax.set_ylabel("roll rate p (rad/s,\npaper sign)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("U, m/s", fontsize=8)
    _legend(axes[-1, 0])
    fit_s = ", ".join(sorted(fit_runs)) or "none"
    fig.suptitle(f"Calibration tried on held-out runs (fitted on: {fit_s})", fontsize=9)
    fig.tight_layout()
    out = [path.with_suffix(".png"), path.with_suffix(".svg")]
    out[0].parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out[0], dpi=110, bbox_inches="tight")
    fig.savefig(out[1], bbox_inches="tight")
    plt.close(fig)
    return out
