"""The comparison figure (rollwing_ros.analysis.figure, issue 24 item 5): the twin's own start,
stop and friction bands marked with their values, the test conditions in the title, the legend
outside the data, no label over another. Read from the matplotlib Figure's artists (no image
hashes), for reference bags analysed as compare analyses them. No ROS graph needed."""

from __future__ import annotations

import math
from itertools import combinations
from pathlib import Path
from typing import Any

import pytest

from rollwing_ros.analysis.conditions import conditions_text, ramp
from rollwing_ros.analysis.figure import figure
from rollwing_ros.analysis.report import analyse
from rollwing_ros.sweep.profile import load_profile

REF = Path(__file__).resolve().parents[2] / "bags" / "reference"


@pytest.fixture(scope="module")
def results() -> list[dict[str, Any]]:
    return [analyse(str(REF / name), 1.0) for name in ("ref_r0_flexible", "ref_r-1_flexible")]


def texts(fig: Any) -> dict[str, Any]:
    """Every non-empty text artist of the figure, by its text."""
    from matplotlib.text import Text

    return {t.get_text(): t for t in fig.findobj(Text) if t.get_text() and t.get_visible()}


def extent(fig: Any, artist: Any) -> Any:
    return artist.get_window_extent(fig.canvas.get_renderer())


def twin_labels(res: dict[str, Any], prefix: str = "") -> list[str]:
    """What the figure must state of the twin's speeds, from compare's own numbers."""
    ex = res["extracted"]
    out = [
        f"{prefix}twin start {ex['start_speed']:.2f} m/s",
        f"{prefix}twin stop {ex['stop_speed']:.2f} m/s",
    ]
    for branch in ("rising", "falling"):
        lo, hi = ex[f"friction_band_{branch}"]
        out.append(f"{prefix}twin friction band, {branch} {lo:.2f}–{hi:.2f} m/s")
    return out


def test_the_twins_speeds_are_labelled_with_their_values_and_the_title_says_the_test(
    results: list[dict[str, Any]],
) -> None:
    import matplotlib.pyplot as plt

    res = results[0]
    fig = figure([res])
    try:
        found = texts(fig)
        for label in twin_labels(res):
            assert label in found, (label, sorted(found))
        # the title: the profile, the surfaces as applied, the wing, the ramp as the profile has it
        prof = load_profile("ref_r0_flexible")
        (head,) = [t for t in found if "Roll rate vs U" in t]
        flat = " ".join(head.split())
        rr = res["recorded_result"]
        up_step = prof.up[1] - prof.up[0]
        for part in (
            "ref_r0_flexible: ",
            f"eta_te = {math.degrees(rr['eta_te']):.1f} deg",
            f"r = {rr['gearing_ratio']:g}",
            "flexible",
            f"up {prof.up[0]:g}–{prof.up[-1]:g} m/s in {up_step:g} m/s steps ({len(prof.up)} points)",
            f"down {prof.down[0]:g}–{prof.down[-1]:g} m/s",
            "rig experimental_rig",
        ):
            assert part in flat, (part, flat)
    finally:
        plt.close(fig)


def test_the_legend_is_outside_the_data_and_no_label_covers_another(
    results: list[dict[str, Any]],
) -> None:
    """Two bags (eight labelled speeds, a four-line title): the legend below the roll-rate axes,
    the speed labels on rows of their own (no two overlap), none over the legend or the title."""
    import matplotlib.pyplot as plt

    fig = figure(results)
    try:
        fig.canvas.draw()
        found = texts(fig)
        labels = [
            *twin_labels(results[0], "ref_r0_flexible: "),
            *twin_labels(results[1], "ref_r-1_flexible: "),
        ]
        boxes = [extent(fig, found[label]) for label in labels]
        for (a, la), (b, lb) in combinations(zip(boxes, labels, strict=True), 2):
            assert not a.overlaps(b), (la, lb)
        main = next(ax for ax in fig.axes if ax.get_legend() is not None)
        legend = extent(fig, main.get_legend())
        assert not legend.overlaps(main.get_window_extent()), "the legend covers the data"
        assert legend.y1 < main.get_window_extent().y0
        assert not legend.overlaps(extent(fig, main.xaxis.label))
        (title,) = [t for t in found.values() if "Roll rate vs U" in t.get_text()]
        for box, label in zip(boxes, labels, strict=True):
            assert not box.overlaps(legend) and not box.overlaps(extent(fig, title)), label
            assert not box.overlaps(main.get_window_extent()), f"{label} is over the data"
        flat = " ".join(title.get_text().split())
        assert "ref_r0_flexible: eta_te" in flat and "ref_r-1_flexible: eta_te" in flat
        assert "r = -1" in flat
    finally:
        plt.close(fig)


def test_a_ramp_of_uneven_steps_and_a_varied_setting_are_said_so() -> None:
    assert ramp([4.0, 5.0, 7.0]) == {"start": 4.0, "stop": 7.0, "step": None, "points": 3}
    assert ramp([]) is None
    text = conditions_text(
        {
            "eta_te_deg": None,
            "gearing_ratio": None,
            "spring_locked": True,
            "up": ramp([4.0, 5.0, 7.0]),
            "down": ramp([6.0, 5.5, 5.0]),
            "repeats": 2,
            "rig": None,
        }
    )
    assert text == (
        "eta_te varied (set during the run), rigid (spring locked); up 4–7 m/s (3 points), "
        "down 6–5 m/s in 0.5 m/s steps (3 points), x 2"
    )
    cut = {"eta_te_deg": 5.0, "up": ramp([4.0, 5.0]), "points_run": 2, "profile_points": 58}
    assert conditions_text(cut) == (
        "eta_te = 5.0 deg; up 4–5 m/s in 1 m/s steps (2 points), as far as it ran: 2 of the "
        "profile's 58 points"
    )
