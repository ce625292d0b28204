import itertools

from herding_planner.caging.assignment import bottleneck_assignment, has_assignment_within
from herding_planner.caging.compiled_arrivals import some_orientation_within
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


@settings(max_examples=300, deadline=None, derandomize=True, database=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 16), st.integers(0, 4))
def test_the_compiled_matching_decides_as_scipy_does(seed, k, extra):
    # Cage acquisition asks, per polygon orientation, whether every vertex gets its own herder
    # in time; the compiled augmenting-path matching must answer as linear_sum_assignment.
    rng = np.random.default_rng(seed)
    times = rng.uniform(0, 10, (3, k + extra, k))
    times[rng.random(times.shape) < rng.uniform(0, 0.6)] = np.inf
    limit = float(rng.uniform(2, 10))
    expected = [has_assignment_within(times[o], limit) for o in range(3)]
    assert [some_orientation_within(times[o:o + 1], limit) for o in range(3)] == expected
    assert some_orientation_within(times, limit) == any(expected)
