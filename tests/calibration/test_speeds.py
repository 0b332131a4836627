"""The speeds file (rollwing_ros.calibration.speeds): the paper's experiment as data, and every
bad entry refused with its file, run and field."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from rollwing_ros.calibration.measurements import MeasurementError
from rollwing_ros.calibration.speeds import PAPER_SPEEDS, read_speeds
from rollwing_ros.calibration.stick_model import START, STOP
from rollwing_ros.validation import paper


def test_the_papers_file_holds_every_printed_experimental_speed() -> None:
    runs = {r.name: r for r in read_speeds(PAPER_SPEEDS)}
    assert set(runs) == {"r0_flexible", "r1_flexible", "r-1_flexible"}
    for r, name in (("0", "r0_flexible"), ("1", "r1_flexible"), ("-1", "r-1_flexible")):
        printed = paper.EXPERIMENT[r]
        speeds = {e.speed for e in runs[name].events}
        assert printed["start_speed"] in speeds
        assert set(printed["experiment_band_rising"]) <= speeds
        if r != "-1":
            assert printed["stop_speed"] in speeds
    r0 = runs["r0_flexible"]
    assert [(e.kind, e.speed) for e in r0.events] == [
        (START, 10.3),
        (STOP, 21.6),
        (START, 24.0),
        (STOP, 23.7),
        (START, 21.5),
        (STOP, 5.4),
    ]
    assert all(e.sigma == 0.3 for e in r0.events)


def test_the_r_minus_1_falling_stop_read_as_the_wing_at_rest_is_reported_and_left_out() -> None:
    """Read as stopped for good at 19.1 m/s on the way down, yet it broke free from rest at
    12 m/s on the way up: the stick rule at rest cannot do both."""
    run = next(r for r in read_speeds(PAPER_SPEEDS, "rest") if r.name == "r-1_flexible")
    assert 19.1 not in {e.speed for e in run.events}
    (why,) = run.excluded
    assert "19.10 m/s" in why and "12.00 m/s" in why and "no parameters" in why
    assert not run.readings


def test_the_r_minus_1_falling_stop_read_as_a_band_top_is_fitted_and_said_so() -> None:
    """By default the same stop is the top of a falling stuck band (a stop, its restart not
    printed): kept, labelled so, and the reading stated."""
    run = next(r for r in read_speeds(PAPER_SPEEDS) if r.name == "r-1_flexible")
    (e,) = [e for e in run.events if e.speed == 19.1]
    assert e.kind == STOP and e.label.endswith("falling band high (stop)")
    (why,) = run.readings
    assert "19.10 m/s" in why and "top of a falling stuck band" in why
    assert not run.excluded
    with pytest.raises(MeasurementError, match="must be one of band, rest"):
        read_speeds(PAPER_SPEEDS, "maybe")


GOOD = yaml.safe_load(PAPER_SPEEDS.read_text())


def _write(tmp_path: Path, data) -> Path:
    p = tmp_path / "speeds.yaml"
    p.write_text(yaml.safe_dump(data))
    return p


def _changed(**run0) -> dict:
    d = yaml.safe_load(PAPER_SPEEDS.read_text())
    d["runs"][0].update(run0)
    for k, v in list(d["runs"][0].items()):
        if v is None:
            del d["runs"][0][k]
    return d


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (_changed(gearing_ratio=None), "run 'r0_flexible': missing gearing_ratio"),
        (_changed(rising={"start": -3.0}), "not a physical speed"),
        (_changed(rising={"start": float("nan")}), "not a physical speed"),
        (_changed(rising={"start": 40.0}), "not a physical speed"),
        (_changed(rising={"start": "fast"}), "a speed must be a number"),
        (_changed(rising={"band": [24.0, 21.6]}), "must rise"),
        (_changed(rising={"band": [21.6]}), "band must be [low, high]"),
        (_changed(rising={"start": 22.0, "band": [21.6, 24.0]}), "must lie below the band"),
        (_changed(rising={"strat": 10.3}), "unknown keys ['strat']"),
        (_changed(rising=None, falling=None), "give the rising or the falling speeds"),
        (_changed(spring_locked="no"), "spring_locked must be true or false"),
        ({**GOOD, "uncertainty": 0.0}, "uncertainty must be a positive number"),
        ({**GOOD, "top_speed": None}, "top_speed must be a positive number"),
        ({**GOOD, "runs": []}, "runs must be a non-empty list"),
        ({**GOOD, "unit": "km/h"}, "unit must be m/s"),
    ],
)
def test_bad_entries_are_refused_by_name(tmp_path: Path, data, message) -> None:
    p = _write(tmp_path, data)
    with pytest.raises(MeasurementError) as err:
        read_speeds(p)
    assert message in str(err.value) and str(p) in str(err.value)


def test_a_file_that_is_not_yaml_or_not_there(tmp_path: Path) -> None:
    with pytest.raises(MeasurementError, match="cannot read"):
        read_speeds(tmp_path / "none.yaml")
    (tmp_path / "bad.yaml").write_text("runs: [\n")
    with pytest.raises(MeasurementError, match="not valid YAML"):
        read_speeds(tmp_path / "bad.yaml")
