"""The aerodynamic deviation notes compute their figures from the results they explain, and an
explanation whose computed premise fails leaves its deviations unexplained.

Small synthetic result trees shaped like aero_cases' (numbers near the real ones), no lattice run.
"""

from __future__ import annotations

import copy
from typing import Any

from rollwing_ros.validation.aero_notes import NOTES
from rollwing_ros.validation.entry import entry
from rollwing_ros.validation.report import EXPLAIN_ABOVE, Cause, deviations, iter_entries

INPUTS = ("alpha", "eta_te", "eta_le")

#: Steady span loading of the study's wing (kn = 10), rounded from the twin's lattice.
SPAN_Y = [0.05, 0.15, 0.25, 0.35, 0.45, 0.55, 0.65, 0.75, 0.85, 0.95]
CL_LOCAL = {
    "alpha": [0.875, 1.277, 1.530, 1.689, 1.773, 1.790, 1.738, 1.609, 1.379, 0.978],
    "eta_te": [0.065, 0.121, 0.187, 0.278, 0.427, 0.809, 0.922, 0.932, 0.854, 0.645],
    "eta_le": [0.0048, 0.0082, 0.0113, 0.0138, 0.0157, 0.0167, 0.0168, 0.0156, 0.0130, 0.0087],
}
CM_QUARTER = {
    "alpha": [0.0996, 0.1255, 0.1351, 0.1385, 0.1394, 0.1393, 0.1381, 0.1347, 0.1255, 0.1003],
    "eta_te": [-0.015, -0.030, -0.051, -0.086, -0.154, -0.354, -0.412, -0.421, -0.392, -0.303],
    "eta_le": [0.0045, 0.0090, 0.0153, 0.0256, 0.0454, 0.1079, 0.1244, 0.1270, 0.1186, 0.0928],
}


def _peak(values: list[float], sign: float) -> tuple[float, float]:
    i = max(range(len(values)), key=lambda j: sign * values[j])
    return values[i], SPAN_Y[i]


def results() -> dict[str, Any]:
    paper_ll = {"alpha": (2.06, 0.55), "eta_te": (1.06, 0.75), "eta_le": (0.024, 0.65)}
    paper_lm = {"alpha": (0.11, 0.25), "eta_te": (-0.47, 0.75), "eta_le": (0.14, 0.75)}
    ll, lm = {}, {}
    for k in INPUTS:
        v, y = _peak(CL_LOCAL[k], 1.0)
        ll[k] = entry(v, paper_ll[k][0], y=y, paper_y=paper_ll[k][1])
        v, y = _peak(CM_QUARTER[k], 1.0 if paper_lm[k][0] > 0 else -1.0)
        lm[k] = entry(v, paper_lm[k][0], y=y, paper_y=paper_lm[k][1])
    transient = [
        {"n_wake": n, "relaxation": 0.992, "CL_alpha_tau5": c, "time_to_steady": 0.55}
        for n, c in ((40, 1.4602), (80, 1.4633), (160, 1.4638), (320, 1.4639))
    ]
    return {
        "table1": {
            "CM_ac_alpha": entry(-2.2e-16, -0.0037, 0.0),
            "CL_alpha": entry(6.283185307179585, 6.271, 6.283185307179586),
        },
        "wing3d": {
            "CL_alpha": entry(1.4639, 1.97),
            "CL_eta_te": entry(0.5240, 0.73),
            "CL_eta_le": entry(0.012458, 0.021),
            "time_to_steady": entry(
                0.6,
                10.0,
                per_input={"alpha": 0.55, "eta_te": 0.6, "eta_le": 0.55},
                criterion="lift stays within 1 % of the direct steady solution",
            ),
            "local_lift_max": ll,
            "local_moment_max": lm,
            "local_moment_reference_axis": "quarter chord, nose up positive, on (1/2) rho U^2 c^2",
            "lattice": {"km": 40, "kn": 10},
            "span_loading": copy.deepcopy(
                {"y": SPAN_Y, "cl_local": CL_LOCAL, "cm_quarter": CM_QUARTER}
            ),
        },
        "convergence": {
            "extrapolated": {
                "alpha": {"extrapolated": 1.3536},
                "eta_te": {"extrapolated": 0.4923},
                "eta_le": {"extrapolated": 0.010446},
            },
            "km_at_kn10": [
                {"km": 10, "alpha": 1.46371, "eta_te": 0.50745, "eta_le": 0.014185},
                {"km": 80, "alpha": 1.46392, "eta_te": 0.52685, "eta_le": 0.012156},
            ],
            "wake": transient,
            "relaxation": [
                {**transient[1], "relaxation": r, "n_wake": 80} for r in (0.95, 0.98, 0.998)
            ],
        },
        "evidence": {
            "helmbold": {
                "aspect_ratio": 2.0,
                "vortex_lattice": 2.5253,
                "helmbold": 2.6026,
                "deviation": 2.5253 / 2.6026 - 1.0,
            },
            "image_variants": {
                "antisymmetric, root 0.125": {"alpha": 1.4639, "eta_te": 0.5240, "eta_le": 0.01246},
                "symmetric, root 0.125": {"alpha": 1.7549, "eta_te": 0.5788, "eta_le": 0.01792},
                "symmetric, root 0.000": {"alpha": 2.5754, "eta_te": 0.6718, "eta_le": 0.02911},
            },
        },
    }


def _routed(res: dict[str, Any]) -> dict[str, tuple[Any, dict[str, dict[str, Any]]]]:
    """Each over-threshold path -> (its note, the entries routed to that note), as deviations()."""
    rows = {
        p: e
        for p, e in iter_entries(res)
        if e.get("deviation") is not None and abs(e["deviation"]) > EXPLAIN_ABOVE
    }
    route = {p: next(fn for k, fn in NOTES.items() if p.startswith(k)) for p in rows}
    return {p: (fn, {q: rows[q] for q in rows if route[q] is fn}) for p, fn in route.items()}


def cause_of(res: dict[str, Any], path: str) -> Cause:
    fn, entries = _routed(res)[path]
    return fn(res, entries)


def unexplained(res: dict[str, Any]) -> list[str]:
    return [ln.split("`")[1] for ln in deviations(res, NOTES) if "**unexplained**" in ln]


def test_on_results_like_the_real_ones_every_deviation_is_explained() -> None:
    res = results()
    assert len(_routed(res)) == 11
    assert unexplained(res) == []
    text = cause_of(res, "wing3d.CL_alpha").text
    assert "-25.7 % (alpha)" in text and "Helmbold's 2.603 (-3.0 %)" in text


def test_every_note_states_the_deviation_it_explains() -> None:
    res = results()
    for path in _routed(res):
        broken = copy.deepcopy(res)
        e = next(e for p, e in iter_entries(broken) if p == path)
        e.update(entry(e["computed"] + 0.01 * abs(e["paper"]), e["paper"]))
        assert cause_of(broken, path).text != cause_of(res, path).text, path


def test_a_failed_helmbold_check_leaves_the_totals_unexplained() -> None:
    res = results()
    res["evidence"]["helmbold"].update(vortex_lattice=2.8, deviation=2.8 / 2.6026 - 1.0)
    text = cause_of(res, "wing3d.CL_alpha").text
    assert "C_L,alpha = 2.800 against Helmbold's 2.603 (+7.6 %)" in text
    assert "not shown sound" in text
    assert unexplained(res) == ["wing3d.CL_alpha", "wing3d.CL_eta_te", "wing3d.CL_eta_le"]


def test_an_image_variant_that_reproduces_the_totals_leaves_them_unexplained() -> None:
    res = results()
    res["evidence"]["image_variants"]["none, root 0.000"] = {
        "alpha": 1.95,
        "eta_te": 0.74,
        "eta_le": 0.0205,
    }
    text = cause_of(res, "wing3d.CL_eta_te").text
    assert "the variant none, root 0.000 gives 1.95 (-1.0 %, alpha)" in text
    assert unexplained(res) == ["wing3d.CL_alpha", "wing3d.CL_eta_te", "wing3d.CL_eta_le"]


def test_refinement_towards_the_paper_leaves_that_total_unexplained() -> None:
    res = results()
    assert "1.354 (-31.3 %, alpha)" in cause_of(res, "wing3d.CL_alpha").text
    res["convergence"]["extrapolated"]["alpha"]["extrapolated"] = 1.9
    text = cause_of(res, "wing3d.CL_alpha").text
    assert "towards the paper's (extrapolated C_L = 1.9 (-3.6 %, alpha))" in text
    assert unexplained(res) == ["wing3d.CL_alpha"]


def test_a_local_peak_off_the_papers_station_is_unexplained() -> None:
    res = results()
    res["wing3d"]["local_lift_max"]["eta_te"]["y"] = 0.55
    text = cause_of(res, "wing3d.local_lift_max.alpha").text
    assert "eta_te (y = 0.55, the paper's 0.75) are not at the paper's stations" in text
    assert unexplained(res) == ["wing3d.local_lift_max.eta_te"]


def test_the_le_surface_must_be_the_one_that_moves_most_with_km() -> None:
    res = results()
    assert "moves its C_L by 14.3 %" in cause_of(res, "wing3d.local_lift_max.eta_le").text
    res["convergence"]["km_at_kn10"][-1]["eta_le"] = 0.0141
    text = cause_of(res, "wing3d.local_lift_max.eta_le").text
    assert "the LE surface is not the most sensitive" in text and "by 0.6 %" in text
    assert unexplained(res) == ["wing3d.local_lift_max.eta_le"]


def test_a_reference_axis_that_fits_all_three_moments_leaves_them_unexplained() -> None:
    res = results()
    text = cause_of(res, "wing3d.local_moment_max.alpha").text
    assert "the best, x = 0.24 c, leaves +9.0 % (alpha)" in text
    # Loads whose quarter-chord moments are the paper's about x = 0.2 c: that axis would fit.
    sl = res["wing3d"]["span_loading"]
    for k, (value, y) in {
        "alpha": (0.11, 0.25),
        "eta_te": (-0.47, 0.75),
        "eta_le": (0.14, 0.75),
    }.items():
        cl = sl["cl_local"][k]
        sl["cm_quarter"][k] = [
            (value if abs(yy - y) < 1e-9 else 0.5 * value) + 0.05 * c
            for yy, c in zip(SPAN_Y, cl, strict=True)
        ]
    text = cause_of(res, "wing3d.local_moment_max.alpha").text
    assert "about x = 0.20 c all three are within 5 % of the paper's" in text
    assert set(unexplained(res)) == {f"wing3d.local_moment_max.{k}" for k in INPUTS}


def test_moments_without_the_span_loading_are_unexplained() -> None:
    res = results()
    del res["wing3d"]["span_loading"]
    assert "no span loading" in cause_of(res, "wing3d.local_moment_max.eta_te").text
    assert set(unexplained(res)) == {f"wing3d.local_moment_max.{k}" for k in INPUTS}


def test_a_slow_wake_leaves_the_settling_time_unexplained() -> None:
    res = results()
    res["convergence"]["wake"][-1]["time_to_steady"] = 12.5
    text = cause_of(res, "wing3d.time_to_steady").text
    assert "settle by tau = 12.50" in text and "with 320 wake elements" in text
    assert unexplained(res) == ["wing3d.time_to_steady"]


def test_cm_alpha_beyond_round_off_or_tolerance_is_unexplained() -> None:
    res = results()
    res["table1"]["CM_ac_alpha"] = entry(0.0163, -0.0037, 0.0)
    text = cause_of(res, "table1.CM_ac_alpha").text
    assert "CM_ac = 0.0163 against the exact 0, more than round-off" in text
    assert "the absolute difference 0.0200 exceeds 0.01" in text
    assert unexplained(res) == ["table1.CM_ac_alpha"]
