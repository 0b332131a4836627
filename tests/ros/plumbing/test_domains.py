"""The domain range tests and runs pick from (ROLLWING_DOMAINS)."""

from __future__ import annotations

import pytest

from rollwing_ros.ros.plumbing.graph import DOMAINS_VARIABLE, domain_range, fresh_domain_id


def test_the_default_range_is_1_to_100(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(DOMAINS_VARIABLE, raising=False)
    assert domain_range() == (1, 100)


def test_fresh_ids_stay_in_the_range_and_do_not_repeat_before_it_wraps(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setenv(DOMAINS_VARIABLE, "150-160")
    ids = [fresh_domain_id() for _ in range(11)]
    assert set(ids) == set(range(150, 161))


@pytest.mark.parametrize("text", ["x", "5-3", "0-300", "1-2-3", "-4"])
def test_a_malformed_range_is_refused_naming_the_variable(text: str) -> None:
    with pytest.raises(ValueError, match=DOMAINS_VARIABLE):
        domain_range(text)


def test_xdist_workers_share_the_range_without_overlap() -> None:
    from workers import worker_share

    assert worker_share(1, 100, 0, 2) == (1, 50) and worker_share(1, 100, 1, 2) == (51, 100)
    assert worker_share(150, 160, 1, 2) == (155, 159)  # 11 ids: one left unused
    with pytest.raises(ValueError, match="cannot be shared"):
        worker_share(5, 5, 0, 2)


def test_this_suite_runs_on_its_workers_share() -> None:
    """Under pytest-xdist this process's ROLLWING_DOMAINS is its worker's share (conftest.py)."""
    import os

    from workers import this_worker

    assert this_worker({"PYTEST_XDIST_WORKER": "gw1", "PYTEST_XDIST_WORKER_COUNT": "2"}) == (1, 2)
    assert this_worker({}) is None
    worker = this_worker()
    if worker is None:
        pytest.skip("not under pytest-xdist")
    lo, hi = (int(x) for x in os.environ[DOMAINS_VARIABLE].split("-"))
    from rollwing_ros.ros.plumbing.domains import MAX_DOMAIN

    assert hi - lo + 1 <= (MAX_DOMAIN + 1) // worker[1]
