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
