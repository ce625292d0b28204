import itertools

from herding_planner.caging.enclosing_circle import smallest_enclosing_circle
from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest


def brute_force(points):
    """Smallest circle through 2 or 3 of the points that holds them all."""
    best = None
    candidates = []
    for a, b in itertools.combinations(points, 2):
        candidates.append(((a + b) / 2, np.linalg.norm(a - b) / 2))
    for a, b, c in itertools.combinations(points, 3):
        m = np.array([[b[0] - a[0], b[1] - a[1]], [c[0] - a[0], c[1] - a[1]]]) * 2
        if abs(np.linalg.det(m)) < 1e-12:
            continue
        rhs = np.array([b @ b - a @ a, c @ c - a @ a])
        centre = np.linalg.solve(m, rhs)
        candidates.append((centre, np.linalg.norm(a - centre)))
    for centre, r in candidates:
        if np.all(np.linalg.norm(points - centre, axis=1) <= r + 1e-9) and (
            best is None or r < best[1]
        ):
            best = (centre, r)
    return best


@settings(max_examples=300, deadline=None, derandomize=True, database=None)
@given(st.integers(0, 2**32 - 1), st.integers(2, 9))
def test_matches_brute_force(seed, count):
    points = np.random.default_rng(seed).uniform(-5, 5, (count, 2))
    centre, radius = smallest_enclosing_circle(points)
    expected_centre, expected_radius = brute_force(points)
    assert radius == pytest.approx(expected_radius, rel=1e-9, abs=1e-9)
    assert np.allclose(centre, expected_centre, atol=1e-7)
    assert np.all(np.linalg.norm(points - centre, axis=1) <= radius * (1 + 1e-9) + 1e-12)


def test_small_cases():
    centre, radius = smallest_enclosing_circle([[1.0, 2.0]])
    assert radius == 0 and np.allclose(centre, [1, 2])
    centre, radius = smallest_enclosing_circle([[0, 0], [2, 0], [1, 0]])  # collinear
    assert radius == pytest.approx(1) and np.allclose(centre, [1, 0])
    with pytest.raises(ValueError):
        smallest_enclosing_circle(np.zeros((0, 2)))
