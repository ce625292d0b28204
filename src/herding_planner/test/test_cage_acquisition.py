"""Cage acquisition (Algorithms 1 and 2): plans re-verified with the caging core."""

import math

from herding_planner.caging.cage_acquisition import (
    acquire_fewest_herders,
    acquire_smallest_cage,
    AcquisitionProblem,
    caging_circle_radius,
)
from herding_planner.caging.cage_verification import verify_cage
from herding_planner.planning.workspace import Workspace
import numpy as np
import pytest
from shapely.geometry import box

FIELD = Workspace.rectangle(0, 0, 8, 5)
STANDBY = np.array(
    [[0.5, 0.5], [4, 0.4], [7.5, 0.5], [7.6, 2.5], [7.5, 4.5], [4, 4.6], [0.5, 4.5], [0.4, 2.5]]
)
SHEEP = np.array([[3.8, 2.4], [4.2, 2.6], [4.1, 2.2]])


def assert_plan_cages_the_reachable_disc(plan, problem, samples=400, seed=0):
    """Independent re-check: random points anywhere the sheep can be at arrival."""
    rng = np.random.default_rng(seed)
    reach = plan.sheep_radius0 + problem.sheep_speed * plan.arrival_time
    radius = reach * np.sqrt(rng.uniform(0, 1, samples))
    angle = rng.uniform(0, 2 * np.pi, samples)
    points = plan.sheep_centre + np.c_[radius * np.cos(angle), radius * np.sin(angle)]
    report = verify_cage(plan.targets, np.vstack([points, problem.sheep]))
    assert report.all_caged
    assert report.min_margin >= problem.safety_margin - 1e-9


def test_caging_circle_satisfies_equation_1():
    r = caging_circle_radius(0.5, 0.1, 6)
    assert r - 0.5 - 0.1 == pytest.approx(r * math.sin(math.pi / 6))
    with pytest.raises(ValueError):
        caging_circle_radius(0.5, 0.1, 2)


@pytest.mark.parametrize('workspace', [None, FIELD])
def test_smallest_cage_with_the_whole_team(workspace):
    problem = AcquisitionProblem(
        STANDBY, SHEEP, sheep_speed=0.04, herder_speed=0.2, safety_margin=0.1, workspace=workspace
    )
    plan = acquire_smallest_cage(problem)
    assert plan.feasible, plan.reason
    assert plan.team_size == 8 and sorted(plan.herders) == list(range(8))
    assert np.allclose(plan.starts, STANDBY[list(plan.herders)])
    # Every herder is in place before the sheep can leave the circle the cage was sized for.
    assert (
        plan.arrival_time <= (plan.sheep_radius - plan.sheep_radius0) / problem.sheep_speed + 1e-9
    )
    travel = np.linalg.norm(plan.targets - plan.starts, axis=1) / problem.herder_speed
    assert travel.max() == pytest.approx(plan.arrival_time)
    assert np.allclose(plan.positions_at(plan.arrival_time), plan.targets)
    assert np.allclose(plan.positions_at(0.0), plan.starts)
    assert np.allclose(np.linalg.norm(plan.targets - plan.sheep_centre, axis=1), plan.cage_radius)
    assert plan.verification is not None and plan.verification.all_caged
    assert_plan_cages_the_reachable_disc(plan, problem)
    times, positions = plan.trajectories(0.5)
    assert times[-1] == pytest.approx(plan.arrival_time) and positions.shape == (len(times), 8, 2)
    if workspace is not None:
        assert workspace.points_free(plan.targets).all()
        assert workspace.segments_free(plan.starts, plan.targets).all()


def test_fewest_herders_uses_no_more_than_the_smallest_cage_team():
    problem = AcquisitionProblem(
        STANDBY, SHEEP[:1], sheep_speed=0.02, herder_speed=0.2, safety_margin=0.05, workspace=FIELD
    )
    plan = acquire_fewest_herders(problem)
    assert plan.feasible, plan.reason
    assert plan.team_size == 3  # the paper's Table 1, ratio 0.10, one sheep
    assert_plan_cages_the_reachable_disc(plan, problem)
    smallest_cage = acquire_smallest_cage(problem)  # Algorithm 1, the whole team
    assert smallest_cage.feasible and plan.team_size <= smallest_cage.team_size == len(STANDBY)
    for size in range(3, len(STANDBY) + 1):  # and any team Algorithm 1 can be given
        assert plan.team_size <= acquire_smallest_cage(problem, team_size=size).team_size


def test_more_and_faster_sheep_need_no_fewer_herders():
    slow = AcquisitionProblem(
        STANDBY, SHEEP[:1], sheep_speed=0.02, herder_speed=0.2, safety_margin=0.05, workspace=FIELD
    )
    faster = AcquisitionProblem(
        STANDBY, SHEEP, sheep_speed=0.08, herder_speed=0.2, safety_margin=0.05, workspace=FIELD
    )
    assert acquire_fewest_herders(faster).team_size >= acquire_fewest_herders(slow).team_size


def test_team_size_for_algorithm_1_picks_the_best_subset():
    problem = AcquisitionProblem(
        STANDBY, SHEEP[:1], sheep_speed=0.02, herder_speed=0.2, safety_margin=0.1, workspace=FIELD
    )
    plan = acquire_smallest_cage(problem, team_size=5)
    assert plan.feasible and plan.team_size == 5 and len(set(plan.herders)) == 5
    assert_plan_cages_the_reachable_disc(plan, problem)


def test_obstacles_block_straight_paths():
    # A closed room around the sheep: a cage outside it still holds them (walls do not
    # matter to the potential), but every straight path must stay clear of the walls.
    wall = box(2.5, 1.0, 5.5, 4.0).difference(box(2.7, 1.2, 5.3, 3.8))
    walled = Workspace.rectangle(0, 0, 8, 5, obstacles=[wall])
    problem = AcquisitionProblem(
        STANDBY,
        [[4.0, 2.5]],
        sheep_speed=0.02,
        herder_speed=0.2,
        safety_margin=0.1,
        workspace=walled,
    )
    plan = acquire_smallest_cage(problem)
    assert plan.feasible, plan.reason
    assert walled.segments_free(plan.starts, plan.targets).all()
    assert walled.points_free(plan.targets).all()
    assert_plan_cages_the_reachable_disc(plan, problem)
    # Herders shut in a room of their own cannot reach any cage.
    pen = box(0.1, 0.1, 2.0, 4.9).difference(box(0.3, 0.3, 1.8, 4.7))
    penned = Workspace.rectangle(0, 0, 8, 5, obstacles=[pen])
    inside = np.array([[0.8, 1.0], [1.3, 2.0], [0.8, 3.0], [1.3, 4.0]])
    problem = AcquisitionProblem(
        inside,
        [[5.5, 2.5]],
        sheep_speed=0.02,
        herder_speed=0.2,
        safety_margin=0.1,
        workspace=penned,
    )
    plan = acquire_fewest_herders(problem)
    assert not plan.feasible and 'in place in time' in plan.reason


def test_infeasible_problems_say_why():
    too_fast = AcquisitionProblem(
        STANDBY[:3], SHEEP, sheep_speed=0.19, herder_speed=0.2, safety_margin=0.1
    )
    plan = acquire_smallest_cage(too_fast)
    assert not plan.feasible and 'spread faster' in plan.reason
    tiny = AcquisitionProblem(
        STANDBY,
        SHEEP,
        sheep_speed=0.08,
        herder_speed=0.2,
        safety_margin=0.1,
        workspace=Workspace.rectangle(3, 1.5, 5, 3.5),
    )
    plan = acquire_fewest_herders(tiny)
    assert not plan.feasible and 'no team' in plan.reason
    assert not acquire_smallest_cage(
        AcquisitionProblem(STANDBY[:2], SHEEP, 0.01, 0.2, 0.1)
    ).feasible


@pytest.mark.parametrize(
    'kwargs, problem',
    [
        ({'sheep_speed': -0.1}, 'sheep_speed'),
        ({'herder_speed': 0.0}, 'herder_speed'),
        ({'safety_margin': 0.0}, 'safety_margin'),
        ({'sheep': np.zeros((0, 2))}, 'at least one sheep'),
        ({'herders': [[0, 0], [np.nan, 1], [2, 2]]}, 'herders: rows'),
    ],
)
def test_bad_parameters_raise(kwargs, problem):
    args = {
        'herders': STANDBY,
        'sheep': SHEEP,
        'sheep_speed': 0.04,
        'herder_speed': 0.2,
        'safety_margin': 0.1,
    }
    args.update(kwargs)
    with pytest.raises(ValueError, match=problem):
        AcquisitionProblem(**args)
