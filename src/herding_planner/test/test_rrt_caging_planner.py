"""The RRT caging planner: paths on the lab maps, every step re-verified independently."""

import time

from herding_planner.caging.cage_verification import verify_cage, verify_cage_reference
from herding_planner.planning.maps import build_map, shipped_map
from herding_planner.planning.path_verification import path_problems
from herding_planner.planning.rrt_caging_planner import (
    CagingPlanner,
    fixed_herders_released,
    PlannerConfig,
)
from herding_planner.planning.rrt_samplers import smallest_cage_radius
from herding_planner.planning.rrt_tree import Deadline
from herding_planner.planning.sheep_prediction import predict_repelled, predict_sheep
import numpy as np
import pytest
from shapely.geometry import box

LAB = {'herder_speed': 0.2, 'sheep_speed': 0.08, 'time_limit': 60.0}


def plan_on(name, **config):
    herding_map = shipped_map(name)
    planner = CagingPlanner(herding_map, PlannerConfig(**{**LAB, **config}))
    return herding_map, planner.plan(herding_map.start_herders, herding_map.start_sheep)


@pytest.mark.parametrize('name', ['lab_narrow_passage', 'lab_clutter', 'lab_corridor'])
def test_guided_plans_on_the_lab_maps_are_valid_step_by_step(name):
    herding_map, result = plan_on(name)
    assert result.success, result.reason
    assert result.steps > 5
    assert path_problems(herding_map, result.configurations, result.sheep, 0.2, 0.08) == []
    # Per step: the displacement, and a herding-phase window that keeps it safe.
    assert np.allclose(
        result.step_displacement,
        np.linalg.norm(np.diff(result.configurations, axis=0), axis=2).max(axis=1),
    )
    assert np.all(result.step_shortest_phase < result.step_longest_phase)
    assert np.all(result.margins > 0)


@pytest.mark.parametrize('name', ['lab_narrow_passage', 'lab_clutter'])
def test_the_shortcut_path_keeps_every_check_and_the_goal(name):
    herding_map, full = plan_on(name, shortcut=False)
    _, short = plan_on(name, shortcut=True)
    assert full.success and short.success, (full.reason, short.reason)
    # One seed grows one tree: the shortcut path keeps nodes of the same branch, fewer of them.
    assert 1 < short.steps < full.steps
    assert np.array_equal(short.configurations[[0, -1]], full.configurations[[0, -1]])
    kept = {tuple(c.ravel()) for c in full.configurations}
    assert all(tuple(c.ravel()) in kept for c in short.configurations)
    assert path_problems(herding_map, short.configurations, short.sheep, 0.2, 0.08) == []
    assert herding_map.contains_goal(short.sheep[-1]).all()
    # Each step beats Proposition 2 for the sheep predicted along the new path.
    assert np.all(short.margins[:-1] > 2.4 * short.step_displacement)


def test_the_team_deforms_to_pass_the_narrow_passage():
    herding_map, result = plan_on('lab_narrow_passage')
    assert result.success, result.reason
    wall = herding_map.workspace.obstacles[0]
    opening = herding_map.workspace.obstacles[1].bounds[1] - wall.bounds[3]
    start_height = np.ptp(result.configurations[0][:, 1])
    in_gap = [c for c in result.configurations if (np.abs(c[:, 0] - 4.0) < 0.3).any()]
    assert in_gap, 'the path never reaches the passage'
    squeezed = min(np.ptp(c[:, 1]) for c in in_gap)
    assert squeezed < start_height and squeezed < opening


def test_the_paper_baseline_plans_a_short_herd():
    # Plain Algorithm 4 explores without guidance; a short herd keeps the test quick.
    lab = shipped_map('lab_empty')
    near_goal = build_map({'bounds': [0, 0, 8, 5], 'goal': [1.15, 2.0, 2.2, 3.0]}, 'near_goal')
    config = PlannerConfig(**{**LAB, 'variant': 'paper', 'time_limit': 120.0})
    result = CagingPlanner(near_goal, config).plan(lab.start_herders, lab.start_sheep)
    assert result.success, result.reason
    assert result.variant == 'paper'
    assert path_problems(near_goal, result.configurations, result.sheep, 0.2, 0.08) == []


def test_same_seed_same_path():
    _, a = plan_on('lab_clutter', seed=3)
    _, b = plan_on('lab_clutter', seed=3)
    assert a.success and np.array_equal(a.configurations, b.configurations)


def test_failures_say_why():
    herding_map = shipped_map('lab_empty')
    planner = CagingPlanner(herding_map, PlannerConfig(**LAB))
    result = planner.plan(herding_map.start_herders, [[5.0, 4.0]])
    assert not result.success and result.reason.startswith('no initial cage')
    # A limit spent before the search starts (0.01 s was enough for a path here at times).
    result = planner.plan(herding_map.start_herders, herding_map.start_sheep, time_limit=1e-6)
    assert not result.success and result.reason.startswith('time out')
    # ... and how far the flock got: the guidance path runs from the flock to the goal.
    assert result.path_length > 4.0
    assert 0.0 <= result.flock_progress < result.path_length
    assert (
        f'the flock got {result.flock_progress:.2f} of {result.path_length:.2f} m' in result.reason
    )
    # A goal walled in on every side.
    ring = box(5.6, 1.4, 7.8, 3.6).difference(box(5.9, 1.7, 7.5, 3.3))
    walled = build_map(
        {
            'bounds': [0, 0, 8, 5],
            'goal': [6.2, 2.0, 7.2, 3.0],
            'obstacles': [
                {
                    'exterior': list(ring.exterior.coords),
                    'holes': [list(h.coords) for h in ring.interiors],
                }
            ],
        },
        'walled',
    )
    result = CagingPlanner(walled, PlannerConfig(**LAB)).plan(
        herding_map.start_herders, herding_map.start_sheep
    )
    assert not result.success and result.reason.startswith('goal unreachable')


def test_a_cpu_time_limit_counts_the_search_not_the_wait():
    # The planner node plans on CPU time: on a machine busy with other processes the
    # search gets its budget all the same, and the wall-clock cap bounds the wait.
    cpu = Deadline(0.2, 'cpu', wall_cap=None)
    time.sleep(0.3)  # waiting uses no CPU
    assert not cpu()
    busy = time.process_time() + 0.25
    while time.process_time() < busy:
        pass
    assert cpu() and 's of CPU' in cpu.spent()
    capped = Deadline(10.0, 'cpu', wall_cap=0.2)
    time.sleep(0.3)
    assert capped()
    herding_map = shipped_map('lab_empty')
    # A limit shorter than the guidance path takes to plan: the search times out at once.
    planner = CagingPlanner(
        herding_map, PlannerConfig(**{**LAB, 'time_clock': 'cpu', 'time_limit': 1e-4})
    )
    result = planner.plan(herding_map.start_herders, herding_map.start_sheep)
    assert not result.success and 's of CPU' in result.reason


@pytest.mark.parametrize(
    'kwargs, problem',
    [
        ({'variant': 'fast'}, 'variant'),
        ({'rho': 0.0}, 'rho'),
        ({'herder_speed': 0}, 'herder_speed'),
        ({'goal_test': 'herders'}, 'goal_test'),
        ({'step_fraction': 1.5}, 'step_fraction'),
        ({'time_clock': 'monotonic'}, 'time_clock'),
        ({'wall_time_cap': 0.0}, 'wall_time_cap'),
    ],
)
def test_bad_configuration_is_refused(kwargs, problem):
    with pytest.raises(ValueError, match=problem):
        PlannerConfig(**kwargs)


def test_sheep_prediction_follows_the_cage_and_settles_away_from_herders():
    c0 = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], float)
    c1 = c0 + [1.0, 0.0]
    moved = predict_sheep(np.array([[1.0, 1.0]]), c0, c1, relaxation=0.0)
    assert np.allclose(moved, [[2.0, 1.0]])
    # Off-centre, the repulsion phase moves it away from the nearest herder, never closer.
    start = np.array([[0.6, 0.7]])
    settled = predict_sheep(start, c0, c0, relaxation=0.3)
    distance = lambda p: np.min(np.linalg.norm(c0 - p, axis=1))  # noqa: E731
    assert distance(settled[0]) > distance(start[0])


def test_the_repulsion_prediction_stands_while_the_herders_move_then_repels():
    c0 = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], float)
    c1 = c0 + [0.4, 0.0]  # the largest move: 0.4 m
    centre = np.array([[1.0, 1.0]])
    # No repulsion time: the sheep stand where they were, not carried with the cage.
    assert np.allclose(predict_repelled(centre, c0, c1, 0.0, 0.2), centre)
    # 2.5 s/m x 0.4 m = 1 s of repulsion at eq. (6)'s speed, away from the two herders
    # now nearest (on the left), never nearer to them.
    moved = predict_repelled(centre, c0, c1, 2.5, 0.2)[0]
    distance = lambda p: np.min(np.linalg.norm(c1 - p, axis=1))  # noqa: E731
    assert moved[0] > 1.1 and abs(moved[1] - 1.0) < 1e-9
    assert distance(moved) > distance(centre[0])
    assert np.linalg.norm(moved - centre[0]) <= 0.2 + 1e-9
    # Two sheep pushed together keep their spacing.
    pair = np.array([[0.7, 1.0], [1.0, 1.0]])
    after = predict_repelled(pair, c0, c1, 2.5, 0.2, spacing=0.3)
    assert np.linalg.norm(after[0] - after[1]) >= 0.3 - 1e-9
    assert after[0, 0] > pair[0, 0]


def test_plans_with_the_repulsion_prediction_are_valid_step_by_step():
    herding_map, result = plan_on(
        'lab_small', repulsion_ratio=2.0, sheep_spacing=0.3, min_margin=0.08, max_nodes=20_000
    )
    assert result.success, result.reason
    assert path_problems(herding_map, result.configurations, result.sheep, 0.2, 0.08) == []
    # Its sheep are the repulsion rule's, step by step.
    for k in range(1, len(result.configurations)):
        expected = predict_repelled(
            result.sheep[k - 1],
            result.configurations[k - 1],
            result.configurations[k],
            2.0 / 0.2,
            0.2,
            0.3,
        )
        assert np.allclose(result.sheep[k], expected)


def test_the_smallest_ring_the_sampler_draws_keeps_the_margin_floor():
    # In a gap narrower than the widest ring the sampler draws its smallest one; a ring
    # below the search's floor would be refused at once, so the gap could not be crossed.
    rng = np.random.default_rng(3)
    for n in range(4, 10):
        for floor in (0.0, 0.05, 0.12):
            sheep = rng.normal(scale=0.12, size=(int(rng.integers(1, 4)), 2)) + [2.0, 1.0]
            radius = smallest_cage_radius(sheep, n, 1.5, 0.1, floor)
            angles = 2 * np.pi * np.arange(n) / n + rng.uniform(0, 2 * np.pi)
            ring = sheep.mean(axis=0) + radius * np.c_[np.cos(angles), np.sin(angles)]
            report = verify_cage(ring, sheep)
            assert report.all_caged and report.min_margin >= floor + 0.02 * 1.5 - 1e-9, (
                n,
                floor,
                report.min_margin,
            )


def test_every_planned_step_beats_proposition_2_by_the_step_slack():
    herding_map, result = plan_on('lab_small', step_slack=0.03, min_margin=0.08)
    assert result.success, result.reason
    need = result.step_displacement * (2.0 + 0.08 / 0.2) + 0.03
    assert np.all(result.margins[:-1] > need)
    assert np.all(result.margins >= min(0.08, result.margins[0]))


@pytest.mark.parametrize('name', ['lab_small', 'lab_narrow_passage'])
def test_with_a_wear_floor_no_planned_step_lets_the_sheep_wear_a_cage_thinner(name):
    herding_map, result = plan_on(
        name,
        step_slack=0.03,
        min_margin=0.12,
        sheep_spacing=0.3,
        wear_floor=0.06,
        max_nodes=100_000,
        time_limit=300.0,
    )
    assert result.success, result.reason
    assert path_problems(herding_map, result.configurations, result.sheep, 0.2, 0.08) == []
    for k in range(result.steps):
        # The sheep where the step starts, run at v_s for the step at full herder speed.
        worst = (
            verify_cage_reference(result.configurations[k + 1], result.sheep[k]).min_margin
            - 0.08 / 0.2 * result.step_displacement[k]
        )
        assert worst >= min(result.margins[k], 0.06) - 1e-9, k


def test_a_start_below_the_margin_floor_may_use_any_margin_above_its_own():
    # The closed-loop demo's state after 36 steps in the opening of lab_narrow_passage:
    # the flock settled (each sheep where every move nears a herder or the other sheep)
    # at 4.4 cm of margin, below the node's floor of 12 cm. With a floor that rose to
    # each node's own margin, 21 attempts of 10 s (and one of 60 s) found no path.
    herding_map = shipped_map('lab_narrow_passage')
    herders = np.array(
        [
            [3.816, 2.6],
            [3.391, 3.025],
            [2.658, 3.057],
            [2.344, 2.383],
            [2.757, 1.9],
            [3.509, 1.968],
        ]
    )
    sheep = np.array(
        [[3.0106261106028396, 2.4978411131789], [2.7617078348424657, 2.3218841478202745]]
    )
    # A node budget, not a time limit, so the outcome does not depend on the machine:
    # with the rising floor the tree had no path at 13 000 nodes; now one comes at 2 447.
    config = PlannerConfig(
        herder_speed=0.2,
        sheep_speed=0.08,
        time_limit=300.0,
        max_nodes=8000,
        seed=0,
        sheep_spacing=0.3,
        min_margin=0.12,
        step_slack=0.02,
    )
    result = CagingPlanner(herding_map, config).plan(herders, sheep)
    assert result.success, result.reason
    assert result.margins[0] < 0.05
    assert np.all(result.margins >= result.margins[0])
    assert path_problems(herding_map, result.configurations, result.sheep, 0.2, 0.08) == []


def _worn_clutter_plan(**config):
    """
    Plan from the cage an escaping pair wore to 3.7 cm in lab_clutter.

    From an offline mission (seed 1, after 127 s), on a node budget far too small to reach
    the goal.
    """
    herding_map = shipped_map('lab_clutter')
    # As logged, to the bit: rounded, herder 0 would touch the clearance of a post.
    herders = np.array(
        [
            [4.079985590352416, 2.680592927919482],
            [4.182771653215847, 3.250871995220149],
            [3.689337327451911, 3.5329405674066683],
            [3.1837599502557836, 3.2131194245836214],
            [3.128464275925866, 2.640062037885109],
            [3.6375288198732676, 2.324300076046715],
        ]
    )
    sheep = np.array(
        [[3.5935963921386747, 2.88481571994638], [3.4633683943481763, 2.6124279591802884]]
    )
    config = PlannerConfig(
        herder_speed=0.2,
        sheep_speed=0.08,
        time_limit=300.0,
        max_nodes=3000,
        seed=3,
        sheep_spacing=0.3,
        min_margin=0.12,
        step_slack=0.03,
        partial_paths=True,
        **config,
    )
    return herding_map, CagingPlanner(herding_map, config).plan(herders, sheep)


def test_a_plan_from_a_worn_cage_first_widens_it_then_herds_from_the_wide_cage():
    # Grown from the thin start itself, the tree keeps about its margin, every step a few
    # millimetres: on this budget the flock gets nowhere.
    herding_map, thin = _worn_clutter_plan()
    assert not thin.success and thin.flock_progress < 0.1, thin.reason
    herding_map, result = _worn_clutter_plan(start_widening=40)
    assert result.success and result.flock_progress > 0.1, result.reason
    assert result.margins[0] < 0.04
    widened = int(np.argmax(result.margins >= 0.12))
    assert result.margins[widened] >= 0.12 and 0 < widened <= 40
    assert np.all(np.diff(result.margins[: widened + 1]) > 0)  # the chain widens at every edge
    assert np.all(result.margins[widened:] >= 0.12 - 1e-12)  # the floor rose with it
    assert np.median(result.step_displacement[widened:]) > 3 * result.step_displacement[0]
    assert (
        path_problems(herding_map, result.configurations, result.sheep, 0.2, 0.08, to_goal=False)
        == []
    )


def _clutter_start_search(**config):
    """
    Plan in lab_clutter with 6 herders about 3 sheep (the campaign's start).

    On a node budget far too small to reach the goal.
    """
    herding_map = shipped_map('lab_clutter')
    herders = np.array(
        [
            [1.75, 2.5],
            [1.375, 3.1495],
            [0.625, 3.1495],
            [0.25, 2.5],
            [0.625, 1.8505],
            [1.375, 1.8505],
        ]
    )
    sheep = np.array([[1.0, 2.6732], [0.85, 2.4134], [1.15, 2.4134]])
    config = PlannerConfig(
        herder_speed=0.2,
        sheep_speed=0.08,
        time_limit=300.0,
        max_nodes=2000,
        seed=1,
        sheep_spacing=0.3,
        min_margin=0.12,
        step_slack=0.03,
        **config,
    )
    return herding_map, sheep, CagingPlanner(herding_map, config).plan(herders, sheep)


def test_a_search_short_of_the_goal_returns_the_path_of_its_farthest_flock_as_a_partial_plan():
    _, _, full_only = _clutter_start_search()
    assert not full_only.success and not full_only.partial and full_only.flock_progress > 0.5
    herding_map, sheep, result = _clutter_start_search(partial_paths=True)
    assert result.success and result.partial and result.steps > 0, result.reason
    assert 'a partial path' in result.reason and 'node budget spent' in result.reason
    # It ends at least min_partial_progress along, in a cage of at least the floor, and
    # every step is a valid caging step; only the goal is not reached.
    assert result.flock_progress >= 0.1 and result.path_length == full_only.path_length
    assert np.all(result.margins >= 0.12)
    assert (
        path_problems(herding_map, result.configurations, result.sheep, 0.2, 0.08, to_goal=False)
        == []
    )
    assert not herding_map.contains_goal(result.sheep[-1]).all()
    assert np.linalg.norm(result.sheep[-1].mean(axis=0) - sheep.mean(axis=0)) > 0.5


def test_a_search_whose_flock_got_too_little_farther_gives_no_partial_plan():
    _, _, result = _clutter_start_search(partial_paths=True, min_partial_progress=100.0)
    assert not result.success and not result.partial and 'node budget spent' in result.reason


def test_fixed_herders_are_released_once_the_others_cage_alone_and_are_nearer():
    sheep = np.array([[2.0, 1.5]])
    a = 2 * np.pi * np.arange(4) / 4
    ring = sheep[0] + 0.5 * np.c_[np.cos(a), np.sin(a)]
    fixed = np.array([False] * 4 + [True])
    assert fixed_herders_released(np.vstack([ring, [[0.9, 1.5]]]), sheep, fixed, 0.05)
    # The fixed herder nearer to the sheep than any free one: it pushes the sheep.
    assert not fixed_herders_released(np.vstack([ring, [[1.7, 1.5]]]), sheep, fixed, 0.05)
    # Without herder 0 the free ones no longer close the ring.
    fixed = np.array([True, False, False, False, False])
    assert not fixed_herders_released(np.vstack([ring, [[0.9, 1.5]]]), sheep, fixed, 0.05)


def test_a_cage_with_a_standing_failed_herder_is_first_closed_without_it():
    # The closed-loop demo with 7 herders (paper Fig. 15): herder 3 failed behind the
    # flock and stands there; the cage still runs through it.
    herding_map = shipped_map('lab_narrow_passage')
    herders = np.array(
        [
            [3.391, 2.415],
            [3.201, 3.113],
            [2.644, 3.271],
            [2.009, 2.794],
            [1.991, 2.128],
            [2.627, 1.770],
            [3.202, 1.869],
        ]
    )
    sheep = np.array([[2.527, 2.743], [2.666, 2.483]])
    fixed = np.array([False, False, False, True, False, False, False])
    config = PlannerConfig(
        herder_speed=0.2,
        sheep_speed=0.08,
        time_limit=300.0,
        max_nodes=20000,
        seed=0,
        sheep_spacing=0.3,
        min_margin=0.12,
        step_slack=0.02,
    )
    assert not fixed_herders_released(herders, sheep, fixed)
    result = CagingPlanner(herding_map, config).plan(herders, sheep, fixed, release_fixed=True)
    assert result.success and result.releases_fixed, result.reason
    assert fixed_herders_released(result.configurations[-1], result.sheep[-1], fixed)
    assert np.all(result.configurations[:, 3] == herders[3])
    problems = path_problems(herding_map, result.configurations, result.sheep, 0.2, 0.08)
    assert problems == [
        'the path ends with sheep outside the goal'
    ]  # it ends where the cage closed


@pytest.mark.parametrize('sheep_x, refused', [(1.319, False), (1.1, True)])
def test_a_sheep_touching_a_wall_is_a_start_and_one_inside_it_is_not(sheep_x, refused):
    # A sheep robot against a wall, seen 1 mm into it (mocap calibration, or the sheep
    # simulator's polygonal walls), must not stop the mission; one inside the wall must.
    herding_map = build_map(
        {'bounds': [0, 0, 3, 3], 'obstacles': [[1.0, 1.0, 1.2, 1.2]], 'goal': [2.4, 2.4, 3, 3]},
        'wall',
    )
    sheep = np.array([[sheep_x, 1.1]])
    a = 2 * np.pi * np.arange(6) / 6
    herders = sheep[0] + 0.6 * np.c_[np.cos(a), np.sin(a)]
    assert herding_map.workspace.points_free(herders).all()
    result = CagingPlanner(herding_map, PlannerConfig(**{**LAB, 'max_nodes': 200})).plan(
        herders, sheep
    )
    assert ('inside an obstacle' in result.reason) == refused, result.reason


def test_an_attempt_ends_at_its_iteration_bound_even_with_nodes_left():
    # A tree whose edges are nearly all refused spends no node budget; without the bound
    # an attempt with no time limit (offline missions) would never end. Here a gap the
    # flock fits through and a cage cannot: no attempt reaches the goal.
    herding_map = build_map(
        {
            'bounds': [0, 0, 6, 3],
            'obstacles': [[3.0, 0.0, 3.2, 1.3], [3.0, 1.7, 3.2, 3.0]],
            'goal': [5, 1, 6, 2],
        },
        'gap',
    )
    sheep = np.array([[1.2, 1.5]])
    a = 2 * np.pi * np.arange(6) / 6
    herders = sheep[0] + 0.6 * np.c_[np.cos(a), np.sin(a)]
    config = PlannerConfig(
        **{**LAB, 'time_limit': 600.0, 'max_nodes': 100_000, 'max_iterations_per_node': 1e-3}
    )
    result = CagingPlanner(herding_map, config).plan(herders, sheep)
    assert not result.success
    assert 'iteration bound reached' in result.reason, result.reason
    assert 100 <= result.iterations < 100 + 32  # stopped at the first batch past the bound
    assert result.tree_size < config.max_nodes


def test_a_start_margin_below_the_step_slack_fails_at_once_and_says_why():
    herding_map = shipped_map('lab_small')
    herders = herding_map.start_herders
    sheep = herders[:1] + np.array([[0.0, 0.0]]) + 0.9 * (herders.mean(axis=0) - herders[:1])
    planner = CagingPlanner(herding_map, PlannerConfig(**{**LAB, 'step_slack': 0.5}))
    result = planner.plan(herders, sheep)
    assert not result.success and 'step slack' in result.reason
    assert result.planning_time < 1.0


def test_a_start_margin_that_allows_no_step_as_long_as_the_node_spacing_fails_at_once():
    herding_map = shipped_map('lab_small')
    herders, sheep = herding_map.start_herders, herding_map.start_sheep
    margin = verify_cage(herders, sheep).min_margin
    # Just above the slack: every child of the start would lie within epsilon of it.
    thin = CagingPlanner(herding_map, PlannerConfig(**{**LAB, 'step_slack': margin - 1e-4}))
    result = thin.plan(herders, sheep)
    assert not result.success and 'too short to leave the start' in result.reason
    assert result.iterations == 0
    # With 2 cm of room the search runs.
    roomier = CagingPlanner(
        herding_map, PlannerConfig(**{**LAB, 'step_slack': margin - 0.02, 'time_limit': 2.0})
    )
    result = roomier.plan(herders, sheep)
    assert result.success or (result.iterations > 0 and 'time out' in result.reason), result.reason
