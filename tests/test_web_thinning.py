"""The thinning of a long run's states for the browser (web/scene.thin_indices): at most `limit`
indices, evenly spread, always the first and the last; every index below `limit` states."""

from __future__ import annotations

import pytest

from momas.web.scene import thin_indices


@pytest.mark.parametrize("count, limit", [(0, 5), (1, 5), (5, 5), (4, 10)])
def test_no_more_states_than_the_limit_are_all_kept(count, limit):
    assert thin_indices(count, limit) == list(range(count))


def test_a_multiple_is_thinned_to_equal_gaps():
    assert thin_indices(1001, 11) == list(range(0, 1001, 100))  # 1000 / 10 gaps of 100


@pytest.mark.parametrize("count, limit", [(30_001, 600), (5001, 2), (997, 50), (101, 100), (12, 7)])
def test_the_first_and_last_are_kept_and_the_gaps_differ_by_one_at_most(count, limit):
    picked = thin_indices(count, limit)
    assert picked[0] == 0 and picked[-1] == count - 1 and len(picked) <= limit
    gaps = [b - a for a, b in zip(picked, picked[1:])]
    assert all(gap > 0 for gap in gaps)  # increasing, each index once
    exact = (count - 1) / (limit - 1)
    assert all(abs(gap - exact) <= 1 for gap in gaps), (min(gaps), max(gaps), exact)
