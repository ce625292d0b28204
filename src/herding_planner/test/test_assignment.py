import itertools

from herding_planner.caging.assignment import bottleneck_assignment
from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest


def brute_force(cost):
    n, k = cost.shape
    best = None
    for rows in itertools.permutations(range(n), k):
        value = max(cost[r, c] for c, r in enumerate(rows))
        if best is None or value < best:
            best = value
    return best


@settings(max_examples=300, deadline=None, derandomize=True, database=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 6), st.integers(0, 2))
def test_min_max_matches_brute_force(seed, k, extra):
    rng = np.random.default_rng(seed)
    cost = rng.uniform(0, 10, (k + extra, k))
    if rng.random() < 0.3:
        cost[rng.random(cost.shape) < 0.2] = np.inf
    found = bottleneck_assignment(cost)
    expected = brute_force(cost)
    if not np.isfinite(expected):
        assert found is None
        return
    rows, cols, value = found
    assert value == pytest.approx(expected)
    assert sorted(cols) == list(range(k)) and len(set(rows)) == k
    assert cost[rows, cols].max() == pytest.approx(value)


def test_shape_is_checked():
    with pytest.raises(ValueError):
        bottleneck_assignment(np.zeros((2, 3)))
