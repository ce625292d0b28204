"""Baseline (b): the authors' code's rule, its paths, and their re-check with Proposition 2."""

from herding_planner.planning.authors_code_baseline import (
    AuthorsCodePlanner,
    AuthorsCodeSettings,
    cage_epsilon,
    cage_epsilon_reference,
    deformation,
    proposition_2_breaks,
)
from herding_planner.planning.maps import build_map
import numpy as np
import pytest

# World units of the benchmark environments (formations about 10 across).
FIELD = build_map(
    {
        'bounds': [0, 0, 40, 40],
        'obstacles': [[14, 0, 18, 22]],
        'goal': [28, 28, 40, 40],
        'robot_radius': 0.28,
    },
    'field',
)


def square(side: float, centre=(0.0, 0.0)) -> np.ndarray:
    h = side / 2.0
    return np.array([[-h, -h], [h, -h], [h, h], [-h, h]]) + centre


def test_the_epsilon_is_half_the_persistence_of_the_widest_hole_in_the_squared_radius_filtration():
    # A square of side 2: its edges enter at (side / 2)^2 = 1, the hole fills at the
    # circumradius^2 = 2: persistence 1, epsilon 0.5.
    assert cage_epsilon(square(2.0)) == pytest.approx(0.5)
    assert cage_epsilon(square(6.0)) == pytest.approx(4.5)
    # Persistence 0.16 < 0.25: no cage by this rule; a lower threshold finds it.
    assert cage_epsilon(square(0.8)) == 0.0
    assert cage_epsilon(square(0.8), threshold=0.1) == pytest.approx(0.08)
    assert cage_epsilon([[0, 0], [1, 0], [2, 0], [3, 0]]) == 0.0  # collinear: no hole


def test_the_compiled_epsilon_is_gudhis_on_random_rings_clouds_and_grids():
    rng = np.random.default_rng(7)
    cases = [square(2.0), np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [1.0, 1.0], [0.0, 1.0]])]
    cases += [np.array([[x, y] for x in range(3) for y in range(k)], float) for k in (1, 2, 3)]
    for _ in range(1500):
        n, scale = int(rng.integers(3, 9)), 10 ** rng.uniform(-1.0, 1.5)
        angles = np.sort(rng.uniform(0.0, 2.0 * np.pi, n))
        radii = scale * (1.0 + 0.3 * rng.uniform(-1.0, 1.0, n))
        ring = np.c_[radii * np.cos(angles), radii * np.sin(angles)]
        cases.append(ring + rng.uniform(-50.0, 50.0, 2))
        cases.append(rng.uniform(-scale, scale, (n, 2)))
    for herders in cases:
        for threshold in (0.25, 0.0):
            expected = cage_epsilon_reference(herders, threshold)
            assert cage_epsilon(herders, threshold) == pytest.approx(expected, rel=1e-9, abs=1e-12)


def test_a_translation_is_no_deformation_and_a_moved_herder_is():
    c0 = square(6.0, (5, 5))
    assert deformation(c0, c0 + [7.0, -3.0]) == pytest.approx(0.0, abs=1e-12)
    c1 = c0.copy()
    c1[0] += [0.8, 0.0]
    # The centroid moved 0.2: that herder deformed by 0.6, the others by 0.2.
    assert deformation(c0, c1) == pytest.approx(0.6)


def test_paths_keep_the_rule_at_every_step_and_end_with_the_herders_in_the_goal():
    start, sheep = square(6.0, (6, 30)), np.array([[6.0, 30.0]])
    result = AuthorsCodePlanner(FIELD, AuthorsCodeSettings(max_nodes=5000)).plan(
        start, sheep, seed=1
    )
    assert result.success, result.reason
    path = result.configurations
    assert np.allclose(path[0], start)
    assert FIELD.contains_goal(path[-1]).all()
    eps = [cage_epsilon(c) for c in path]
    assert min(eps) > 0
    for k in range(len(path) - 1):
        assert deformation(path[k], path[k + 1]) < 0.5 * max(eps[k], eps[k + 1])
        assert FIELD.workspace.segments_free(path[k], path[k + 1]).all()
    # The sheep our prediction carries along: one position per configuration.
    assert result.sheep.shape == (len(path), 1, 2)
    assert result.variant == 'authors_code'


def test_the_same_seed_gives_the_same_path():
    start, sheep = square(6.0, (6, 30)), np.array([[6.0, 30.0]])
    planner = AuthorsCodePlanner(FIELD, AuthorsCodeSettings(max_nodes=5000))
    first, again = planner.plan(start, sheep, seed=3), planner.plan(start, sheep, seed=3)
    assert first.success and np.array_equal(first.configurations, again.configurations)


def test_a_start_without_a_hole_or_in_collision_is_refused():
    planner = AuthorsCodePlanner(FIELD)
    assert not planner.plan(square(0.8, (6, 30)), [[6, 30]]).success
    assert not planner.plan(square(2.0, (16, 10)), [[16, 10]]).success  # inside the obstacle


def test_a_node_budget_ends_the_search():
    # The goal lies beyond the wall of a closed room: no path, the budget ends it.
    walled = build_map(
        {
            'bounds': [0, 0, 40, 40],
            'obstacles': [[20, 0, 22, 40]],
            'goal': [28, 28, 40, 40],
            'robot_radius': 0.28,
        },
        'walled',
    )
    result = AuthorsCodePlanner(walled, AuthorsCodeSettings(max_nodes=300)).plan(
        square(6.0, (6, 30)), [[6, 30]]
    )
    assert not result.success
    assert result.tree_size == 300 and 'node budget' in result.reason


def test_proposition_2_flags_a_long_step_and_passes_a_short_one():
    c0, sheep = square(6.0, (10, 10)), np.array([[10.0, 10.0]])
    # A sheep in the middle of a square of side 6 has a margin of 3 sqrt(2) - 3 = 1.24:
    # enough for a step of 0.1 at v_s = v_r (margin > 3 eps_r), not for one of 5.
    short = np.array([c0, c0 + [0.1, 0.0]])
    long = np.array([c0, c0 + [5.0, 0.0]])
    flock = np.array([sheep, sheep])
    assert proposition_2_breaks(short, flock, 1.0, 1.0) == 0
    assert proposition_2_breaks(long, flock, 1.0, 1.0) == 1
