"""The rolling deviation notes compute their figures from the results they explain, and an
explanation whose computed premise fails leaves its deviations unexplained.

Small synthetic result trees shaped like rolling_cases' (numbers near the real ones), no model run.
"""

from __future__ import annotations

import copy
from typing import Any

import pytest

from rollwing_ros.aeroelastic.units import KGF
from rollwing_ros.validation.entry import entry
from rollwing_ros.validation.report import EXPLAIN_ABOVE, Cause, deviations, iter_entries
from rollwing_ros.validation.rolling_notes import NOTES

LAMBDA_R_PAPER = {"3": 1.1, "2": 0.6, "1": 0.4, "0": 0.3, "-1": 0.2, "-2": 0.15}
#: lambda_R / g of each r (all within the paper's printed precision here).
LAMBDA_R_OVER_G = {"3": 1.104, "2": 0.615, "1": 0.421, "0": 0.317, "-1": 0.23, "-2": 0.152}
PAPER = {
    "-1": {"start": 12.0, "reversal": 21.5, "band": [19.0, 23.0]},
    "0": {"start": 10.3, "reversal": 23.6, "band": [21.5, 25.0]},
    "1": {"start": 7.5, "reversal": 26.5, "band": [25.0, 27.0]},
}
OURS = {
    "-1": {
        "reversal": 22.51,
        "band": [21.09, 23.55],
        "band_cal": [20.07, 23.99],
        "start": 8.354,
        "start_cal": 10.77,
        "conv": {"reversal": 23.50, "start": 8.729, "start_cal": 10.70},
        "path": [21.34, 22.31, 22.86, 23.16],
    },
    "0": {
        "reversal": 24.94,
        "band": [23.78, 25.85],
        "band_cal": [23.03, 26.25],
        "start": 8.131,
        "start_cal": 10.3,
        "conv": {"reversal": 25.90, "start": 8.392, "start_cal": 10.3},
        "path": [24.11, 24.86, 25.32, 25.58],
    },
    "1": {
        "reversal": 28.23,
        "band": [27.31, 28.99],
        "band_cal": [26.77, 29.33],
        "start": 7.938,
        "start_cal": 9.938,
        "conv": {"reversal": 29.14, "start": 8.197, "start_cal": 9.985},
        "path": [28.07, 28.37, 28.65, 28.82],
    },
}


def results() -> dict[str, Any]:
    lam = {k: v * KGF for k, v in LAMBDA_R_OVER_G.items()}
    exp: dict[str, Any] = {
        "friction_calibrated": {
            "moment_kgf_m": 3.16e-4,
            "paper_average_kgf_m": 2.10e-4,
            "per_r_from_paper_start_speeds_kgf_m": {"-1": 3.67e-4, "0": 3.16e-4, "1": 1.89e-4},
        },
        "units_check": {
            "reversal_speed_r0_kgf_reading": OURS["0"]["reversal"],
            "reversal_speed_r0_newton_reading": 7.96,
            "paper": PAPER["0"]["reversal"],
        },
        "lattice": {"km": 40, "kn": 10},
        "convergence": [
            {
                "km": km,
                "kn": kn,
                **{k: {"reversal_speed_no_friction": o["path"][i]} for k, o in OURS.items()},
            }
            for i, (km, kn) in enumerate(((10, 5), (20, 10), (40, 20), (80, 40)))
        ],
    }
    for k, o in OURS.items():
        p = PAPER[k]
        exp[k] = {
            "reversal_speed_no_friction": entry(o["reversal"], p["reversal"]),
            "friction_band": {
                "band": o["band"],
                "paper_band": p["band"],
                "low": entry(o["band"][0], p["band"][0]),
                "high": entry(o["band"][1], p["band"][1]),
            },
            "friction_band_calibrated_M_d": o["band_cal"],
            "start_speed": entry(o["start"], p["start"]),
            "start_speed_calibrated": entry(o["start_cal"], p["start"]),
            "converged": {
                "reversal_speed_no_friction": entry(o["conv"]["reversal"], p["reversal"]),
                "start_speed": entry(o["conv"]["start"], p["start"]),
                "start_speed_calibrated": entry(o["conv"]["start_cal"], p["start"]),
            },
        }
    return {
        "rolling": {
            "lambda_R": {
                k: entry(v, LAMBDA_R_PAPER[k], lambda_R_over_g=v / KGF) for k, v in lam.items()
            },
            "sign_switch_lambda": entry(lam["0"], LAMBDA_R_PAPER["0"], lambda_R_r0=lam["0"]),
        },
        "experiment": exp,
        "wing3d": {
            "local_lift_max": {
                "eta_te": entry(0.932, 1.06, y=0.75, paper_y=0.75),
                "eta_le": entry(0.0168, 0.024, y=0.65, paper_y=0.65),
            }
        },
    }


def _routed(res: dict[str, Any]) -> dict[str, tuple[Any, dict[str, dict[str, Any]]]]:
    """Each over-threshold path -> (its note, the entries routed to that note), as deviations()."""
    rows = {
        p: e
        for p, e in iter_entries(res)
        if e.get("deviation") is not None and abs(e["deviation"]) > EXPLAIN_ABOVE
    }
    first = {p: next((fn for k, fn in NOTES.items() if p.startswith(k)), None) for p in rows}
    route = {p: fn for p, fn in first.items() if fn is not None}
    return {p: (fn, {q: rows[q] for q in route if route[q] is fn}) for p, fn in route.items()}


def cause_of(res: dict[str, Any], path: str) -> Cause:
    fn, entries = _routed(res)[path]
    return fn(res, entries)


def unexplained(res: dict[str, Any]) -> list[str]:
    """The paths these notes leave unexplained (the wing3d entries are the aerodynamic notes')."""
    return [
        p
        for ln in deviations(res, NOTES)
        if "**unexplained**" in ln and not (p := ln.split("`")[1]).startswith("wing3d.")
    ]


def test_on_results_like_the_real_ones_every_deviation_is_explained() -> None:
    res = results()
    assert len(_routed(res)) > 20
    assert unexplained(res) == []
    text = cause_of(res, "experiment.0.reversal_speed_no_friction").text
    assert "Does not hold" not in text
    assert "+5.7 %" in text and "24.9 m/s" in text and "8.0 m/s" in text


def test_every_note_states_the_deviation_it_explains() -> None:
    res = results()
    for path in _routed(res):
        broken = copy.deepcopy(res)
        e = next(e for p, e in iter_entries(broken) if p == path)
        e.update(entry(e["computed"] + 0.01 * abs(e["paper"]), e["paper"]))
        assert cause_of(broken, path).text != cause_of(res, path).text, path


def test_lambda_r_outside_the_printed_precision_is_unexplained() -> None:
    res = results()
    assert "0.230 against 0.2 +- 0.05" in cause_of(res, "rolling.lambda_R.-1").text
    lr = res["rolling"]["lambda_R"]["-1"]
    lr.update(entry(0.252 * KGF, 0.2))  # the real r = -1: 26 % over the paper after the factor g
    text = cause_of(res, "rolling.lambda_R.-1").text
    assert "Does not hold: for r = -1 the factor g leaves 0.252 against 0.2 +- 0.05" in text
    assert "(+26.0 %)" in text
    assert unexplained(res) == ["rolling.lambda_R.-1"]


def test_lambda_r_needs_the_reversal_speeds_to_rule_out_a_factor_g_in_the_aerodynamics() -> None:
    res = results()
    res["experiment"]["units_check"]["reversal_speed_r0_newton_reading"] = 23.0
    assert "the reading with a factor g is as close" in cause_of(res, "rolling.lambda_R.0").text
    assert set(unexplained(res)) == {f"rolling.lambda_R.{k}" for k in LAMBDA_R_PAPER} | {
        p for p in _routed(res) if "reversal" in p
    }


def test_a_switch_away_from_lambda_r_at_r0_is_unexplained() -> None:
    res = results()
    s = res["rolling"]["sign_switch_lambda"]
    s.update(entry(1.2 * s["lambda_R_r0"], s["paper"]))
    assert "+20.0 % from our lambda_R at r = 0" in cause_of(res, "rolling.sign_switch_lambda").text
    assert unexplained(res) == ["rolling.sign_switch_lambda"]


def test_a_converged_reversal_below_the_twin_lattice_is_unexplained() -> None:
    res = results()
    e = res["experiment"]["1"]["converged"]["reversal_speed_no_friction"]
    e.update(entry(28.0, e["paper"]))  # below the twin lattice's 28.23
    text = cause_of(res, "experiment.1.converged.reversal_speed_no_friction").text
    assert "r = 1 converged +5.7 %" in text
    assert "Does not hold: for r = 1 the converged value is not higher" in text
    assert unexplained(res) == ["experiment.1.converged.reversal_speed_no_friction"]


def test_the_reversal_note_follows_the_refinement_path() -> None:
    res = results()
    res["experiment"]["convergence"][0]["0"]["reversal_speed_no_friction"] = 23.6
    assert "+0.0 % at 10x5" in cause_of(res, "experiment.0.reversal_speed_no_friction").text


def test_the_kilogram_force_reading_must_be_the_closer_one() -> None:
    res = results()
    res["experiment"]["units_check"]["reversal_speed_r0_kgf_reading"] = 40.0
    text = cause_of(res, "experiment.0.reversal_speed_no_friction").text
    assert "gives 40.0 m/s at r = 0" in text and "not the closer one" in text
    assert {p for p in _routed(res) if "reversal" in p} <= set(unexplained(res))


def test_a_start_against_its_moment_mismatch_is_unexplained() -> None:
    res = results()
    per = res["experiment"]["friction_calibrated"]["per_r_from_paper_start_speeds_kgf_m"]
    text = cause_of(res, "experiment.1.start_speed").text
    assert "a factor 1.94 between r = -1 and r = 1" in text
    per["1"] = 2.5e-4  # now the paper's M_d is less than r = 1 needs, yet it starts late
    text = cause_of(res, "experiment.1.start_speed").text
    assert "a factor 1.47 between r = -1 and r = 1" in text
    assert "against their moment mismatch: r = 1 (twin, paper's M_d 0.84 times" in text
    assert set(unexplained(res)) == {
        "experiment.1.start_speed",
        "experiment.1.converged.start_speed",
    }


def test_one_moment_for_every_start_leaves_the_starts_unexplained() -> None:
    res = results()
    res["experiment"]["friction_calibrated"]["per_r_from_paper_start_speeds_kgf_m"] = {
        "-1": 3.2e-4,
        "0": 3.16e-4,
        "1": 3.1e-4,
    }
    text = cause_of(res, "experiment.0.start_speed").text
    assert "agree to a factor 1.03" in text
    starts = {p for p in _routed(res) if ".start" in p}
    assert starts <= set(unexplained(res))


def test_surface_loads_above_the_paper_void_the_start_explanation() -> None:
    res = results()
    res["wing3d"]["local_lift_max"]["eta_le"] = entry(0.03, 0.024, y=0.65, paper_y=0.65)
    assert "+25.0 % (eta_le)" in cause_of(res, "experiment.0.start_speed").text
    assert {p for p in _routed(res) if ".start" in p} == set(unexplained(res))


def test_a_band_wider_than_the_papers_is_unexplained() -> None:
    res = results()
    b = res["experiment"]["1"]["friction_band"]
    text = cause_of(res, "experiment.1.friction_band.low").text
    assert "r = 1: [27.3, 29.0] m/s (width 1.68)" in text
    b["band"] = [27.31, 29.9]
    b["high"] = entry(29.9, 27.0)
    res["experiment"]["1"]["friction_band_calibrated_M_d"] = [26.5, 30.5]
    text = cause_of(res, "experiment.1.friction_band.low").text
    assert "Does not hold: these bands are not narrower" in text and "(width 2.59)" in text
    assert set(unexplained(res)) == {
        "experiment.1.friction_band.low",
        "experiment.1.friction_band.high",
    }


def test_a_band_that_does_not_widen_with_the_moment_is_unexplained() -> None:
    res = results()
    res["experiment"]["0"]["friction_band_calibrated_M_d"] = [24.0, 25.5]
    text = cause_of(res, "experiment.0.friction_band.low").text
    assert "0.72 times as wide" in text and "do not widen" in text
    assert {p for p in _routed(res) if "friction_band" in p} == set(unexplained(res))


@pytest.mark.parametrize("printed, half", [(1.1, 0.05), (0.15, 0.005), (10.0, 0.5)])
def test_the_printed_precision_is_half_a_unit_of_the_last_digit(
    printed: float, half: float
) -> None:
    from rollwing_ros.validation.rolling_notes import _half_unit

    assert _half_unit(printed) == pytest.approx(half)
