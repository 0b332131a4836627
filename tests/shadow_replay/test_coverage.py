"""Calibration's uncertainty holds on a small coverage study (rollwing_ros.shadow_replay.coverage):
six twin runs of random, known parameters (R30A noise on, r = +1 or -1), each calibrated from the
nominal values, never the truth; the truths lie in the posterior's 95 % intervals, and every
interval is bounded, so a fit that returned its start with narrow intervals, or that reported
unbounded ones, fails. scripts/bench/bench_coverage.py is the same study at 40 runs
(docs/benchmarks/bench_coverage.txt). The counting itself is checked on made-up posteriors."""

from __future__ import annotations

import math

import pytest

from rollwing_ros.calibration.forms import FORMS, PHYSICAL_EFFECTIVENESS
from rollwing_ros.calibration.parameters import (
    BREAKAWAY,
    LE,
    PARAMETERS,
    SLIDING,
    STIFFNESS,
    TE,
)
from rollwing_ros.shadow_replay import coverage as cv

RUNS, SEED = 6, 23
#: Of the judged (case, parameter) pairs, at least this fraction inside its 95 % interval
#: (calibrated intervals over 30 independent pairs fall below it with probability ~0.1 %; the
#: benchmark measured 94.8 % over 194 pairs).
MIN_COVERAGE = 0.8
#: The widest interval allowed, as a fraction of the true value (the benchmark's widest over
#: 40 runs: stiffness 36 %, trailing-edge factor 36 %).
WIDTH_LIMIT = {STIFFNESS: 0.5, TE: 0.5}
#: The friction moments' limits hold where a start and a stop were measured on each branch
#: (CaseResult.friction_bracketed; benchmark: breakaway up to 41 %, bracket-limited, the one
#: start in a 2 m/s bracket and the moment going as U^2; sliding up to 6 %). In runs where the
#: wing rolled only about reversal (r = -1, two or four events) nothing measured bounds the
#: friction from the other side, and the benchmark's intervals reach 2.6 and 5.9 times the
#: value: there they must be finite and narrower than the prior's factor range (0.02-20).
FRICTION_LIMIT = {BREAKAWAY: 0.6, SLIDING: 0.5}
#: The leading-edge factor is hardly determined by one run at one gearing ratio under
#: measurements.py's roll-rate weights (1 % or 0.02 rad/s, over 100 times what the twin's
#: steady points scatter by): its interval is most of its prior's, (0.05, 1.0), and must lie
#: within it.


@pytest.fixture(scope="module")
def study() -> cv.Study:
    return cv.run_study(RUNS, seed=SEED, workers=2)


@pytest.mark.slow
def test_starting_values_are_never_the_truth(study: cv.Study) -> None:
    for r in study.results:
        for j in r.judged:
            assert abs(j.start - j.truth) > 1e-3 * abs(j.truth), (r.case.index, j.name)


@pytest.mark.slow
def test_every_run_calibrates_and_is_judged(study: cv.Study) -> None:
    assert len(study.results) == RUNS
    for r in study.results:
        assert not r.error, r.error
        assert r.trips == 0 and r.rejected == 0, (r.case.index, r.trips, r.rejected)
        assert [j.name for j in r.judged] == list(cv.PARAMETERS)
    # both gearing ratios occur at this seed, and so do runs that bracket the friction
    assert {r.case.gearing for r in study.results} == {1.0, -1.0}
    assert sum(r.friction_bracketed for r in study.results) >= 3


@pytest.mark.slow
def test_truths_lie_in_the_95_percent_intervals(study: cv.Study) -> None:
    _, total = cv.summarise(study.results)
    print("\n".join(cv.report(study)))
    assert total.failed == 0
    assert total.judged >= 0.8 * RUNS * len(cv.PARAMETERS), "most parameters judged, not held"
    assert total.coverage >= MIN_COVERAGE, (total.inside, total.judged)


@pytest.mark.slow
def test_every_interval_is_bounded(study: cv.Study) -> None:
    lo_le, hi_le = FORMS[cv.FORM].bounds.get(LE, PHYSICAL_EFFECTIVENESS)
    for r in study.results:
        for j in r.judged:
            if j.status == cv.HELD:
                continue
            where = (
                f"case {r.case.index} {j.name}: [{j.low:.5g}, {j.high:.5g}], truth {j.truth:.5g}"
            )
            assert math.isfinite(j.low) and math.isfinite(j.high) and j.high > j.low, where
            assert j.low > 0.0, where
            if j.name == LE:
                assert lo_le <= j.low and j.high <= hi_le, where
            elif j.name in FRICTION_LIMIT:
                limit = FRICTION_LIMIT[j.name] if r.friction_bracketed else PARAMETERS[j.name].hi
                assert j.width < limit, f"{where}: {100 * j.width:.0f} % wide"
            else:
                assert j.width < WIDTH_LIMIT[j.name], f"{where}: {100 * j.width:.0f} % wide"


# The counting, on made-up posteriors (fast)

TRUTH = {STIFFNESS: 0.3, BREAKAWAY: 0.006, SLIDING: 0.0015, TE: 0.8, LE: 0.7}
START = {STIFFNESS: 0.31, BREAKAWAY: 0.0062, SLIDING: 0.0019, TE: 1.0, LE: 1.0}


def test_judge_counts_inside_outside_and_held() -> None:
    intervals = {
        STIFFNESS: (0.28, 0.32),  # inside
        BREAKAWAY: (0.0061, 0.007),  # outside, above
        SLIDING: (0.0015, 0.0016),  # on the edge: inside
        TE: (0.81, 0.83),  # outside
    }  # LE held: not in the posterior
    judged = cv.judge(
        list(intervals),
        intervals.__getitem__,
        lambda n: sum(intervals[n]) / 2,
        TRUTH,
        START,
        fitted={},
        held={LE: "the data determine only a combination of it with torsional_stiffness"},
        bounds=FORMS[cv.FORM].bounds,
    )
    status = {j.name: j.status for j in judged}
    assert status == {
        STIFFNESS: cv.INSIDE,
        BREAKAWAY: cv.OUTSIDE,
        SLIDING: cv.INSIDE,
        TE: cv.OUTSIDE,
        LE: cv.HELD,
    }
    by = {j.name: j for j in judged}
    assert by[STIFFNESS].width == pytest.approx(0.04 / 0.3)
    assert by[BREAKAWAY].z < -1.0 and by[TE].z < -1.0 and by[STIFFNESS].z == pytest.approx(0.0)
    assert by[TE].prior_share == pytest.approx(0.02 / 0.95)  # an absolute parameter
    assert math.isnan(by[STIFFNESS].prior_share)  # a relative one
    assert "combination" in by[LE].reason
    result = cv.CaseResult(cv.Case(0, TRUTH, 1.0, 1, 2), judged)
    per, total = cv.summarise([result])
    assert (total.inside, total.outside, total.held, total.judged) == (2, 2, 1, 4)
    assert per[LE].judged == 0 and math.isnan(per[LE].coverage)
    assert total.coverage == pytest.approx(0.5)


def test_failed_cases_count_as_not_covered() -> None:
    judged = [cv.Judged(n, TRUTH[n], START[n], cv.FAILED, reason="boom") for n in cv.PARAMETERS]
    _, total = cv.summarise([cv.CaseResult(cv.Case(0, TRUTH, -1.0, 1, 2), judged, error="boom")])
    assert total.judged == 5 and total.inside == 0 and total.coverage == 0.0


def test_binomial_ranges() -> None:
    lo, hi = cv.clopper_pearson(30, 30)
    assert hi == 1.0 and lo == pytest.approx(0.025 ** (1 / 30))  # the exact all-inside bound
    assert cv.clopper_pearson(0, 10)[0] == 0.0
    lo, hi = cv.clopper_pearson(184, 194)
    assert lo < 184 / 194 < hi and lo > 0.90 and hi < 0.98
    a, b = cv.expected_range(200)
    assert a <= 190 <= b and a > 180 and b <= 200


def test_draws_stay_in_their_ranges_and_never_start_at_the_truth() -> None:
    nominal = {STIFFNESS: 0.3, BREAKAWAY: 0.006, SLIDING: 0.002, TE: 1.0, LE: 1.0}
    cases = cv.draw_cases(200, 5, nominal)
    assert cases == cv.draw_cases(200, 5, nominal)  # seeded
    for c in cases:
        for n, (lo, hi) in cv.FACTOR_RANGES.items():
            assert lo <= c.truth[n] / nominal[n] <= hi
        for n, (lo, hi) in cv.ABSOLUTE_RANGES.items():
            assert lo <= c.truth[n] <= hi
        assert c.truth[SLIDING] <= c.truth[BREAKAWAY]
        assert c.gearing in (1.0, -1.0)
    assert {c.gearing for c in cases} == {1.0, -1.0}
    assert len({c.noise_seed for c in cases}) == len(cases)
