"""
The paper's own simulation environments (shared/envs).

They load, and the planner crosses the narrowest passage of Table 2 with every step re-verified.
"""

import pathlib

from herding_planner.planning.maps import (
    load_benchmark_environment,
    load_map,
    MapError,
    MapRepairWarning,
)
from herding_planner.planning.path_verification import path_problems
from herding_planner.planning.rrt_caging_planner import CagingPlanner, PlannerConfig
from herding_planner.planning.statistics_mode import DIAMETER, random_start
import numpy as np
import pytest

ENVS = pathlib.Path(__file__).resolve().parents[1].parent / 'shared' / 'envs'
FILES = sorted(p.name for p in ENVS.glob('*.json') if p.name != 'robot_meshes.json')


def test_the_environments_are_there():
    assert (
        'narrow_passage_90deg_0.3.json' in FILES and 'random_polygons_really_planar.json' in FILES
    ), f'benchmark environments missing from {ENVS}'


@pytest.mark.parametrize('name', FILES)
def test_environment_loads(name):
    try:
        env = load_benchmark_environment(ENVS / name)
    except MapError as exc:
        assert 'names no goal' in str(exc)  # the bug trap has no default goal
        env = load_benchmark_environment(ENVS / name, goal=(-45, -45, -30, -30))
    assert env.workspace.extent[0] == pytest.approx(-50.0)
    assert env.workspace.robot_radius == pytest.approx(0.28)
    assert env.workspace.free.area > 0.5 * 100 * 100


@pytest.mark.parametrize('n', [4, 7])
def test_guided_planner_crosses_the_narrowest_passage(n):
    env = load_benchmark_environment(ENVS / 'narrow_passage_90deg_0.3.json')  # gap 6, ratio 0.6
    herders, sheep = random_start(env, n, 1, np.random.default_rng(n))
    assert np.max(np.linalg.norm(herders[:, None] - herders[None], axis=-1)) == pytest.approx(
        DIAMETER
    )
    config = PlannerConfig(
        herder_speed=1.0, sheep_speed=1.0, goal_test='sheep_and_herders', time_limit=60
    )
    result = CagingPlanner(env, config).plan(herders, sheep, seed=0)
    assert result.success, result.reason
    assert (
        path_problems(env, result.configurations, result.sheep, 1.0, 1.0, 'sheep_and_herders')
        == []
    )
    # The flock went through the gap between the wedge tips (gap 6, less than the
    # formation's diameter 10), so the herders there must have closed in.
    bottom_tip = max(o.bounds[3] for o in env.workspace.obstacles if o.bounds[1] < 0)
    top_tip = min(o.bounds[1] for o in env.workspace.obstacles if o.bounds[3] > 0)
    assert top_tip - bottom_tip == pytest.approx(6.0, abs=0.01)
    assert (result.sheep[0][:, 0] > 0).all() and (result.sheep[-1][:, 0] < 0).all()
    at_gap = np.concatenate([c[np.abs(c[:, 0]) < 0.5] for c in result.configurations])
    slope = np.abs(at_gap[:, 0])  # the 90-degree wedges open at 45 degrees
    assert (
        len(at_gap)
        and ((at_gap[:, 1] > bottom_tip - slope) & (at_gap[:, 1] < top_tip + slope)).all()
    )


def test_two_and_three_sheep_starts_are_caged():
    env = load_benchmark_environment(ENVS / 'narrow_passage_90deg_0.5.json')
    from herding_planner.caging.cage_verification import verify_cage

    for count in (2, 3):
        herders, sheep = random_start(env, 6, count, np.random.default_rng(count))
        assert sheep.shape == (count, 2) and verify_cage(herders, sheep).all_caged


def _winding(ring: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Return the winding number of the closed ``ring`` about each point (signed crossings)."""
    winding = np.zeros(len(points), dtype=int)
    for (x0, y0), (x1, y1) in zip(ring, np.roll(ring, -1, axis=0)):
        side = (x1 - x0) * (points[:, 1] - y0) - (points[:, 0] - x0) * (y1 - y0)
        up = (y0 <= points[:, 1]) & (y1 > points[:, 1]) & (side > 0)
        down = (y0 > points[:, 1]) & (y1 <= points[:, 1]) & (side < 0)
        winding += up.astype(int) - down.astype(int)
    return winding


def _crossings(ring: np.ndarray, points: np.ndarray) -> np.ndarray:
    """How often a ray from each point towards +x crosses the ring (odd: inside, even-odd rule)."""
    count = np.zeros(len(points), dtype=int)
    for (x0, y0), (x1, y1) in zip(ring, np.roll(ring, -1, axis=0)):
        straddles = (y0 > points[:, 1]) != (y1 > points[:, 1])
        with np.errstate(divide='ignore', invalid='ignore'):
            x_at = x0 + (points[:, 1] - y0) * (x1 - x0) / (y1 - y0)
        count += (straddles & (points[:, 0] < x_at)).astype(int)
    return count


def test_outlines_that_touch_or_cross_themselves_are_repaired_without_shrinking_an_obstacle():
    import json

    import shapely

    path = ENVS / 'malformed' / 'self_touching_rings.json'
    with pytest.warns(MapRepairWarning) as caught:
        env = load_benchmark_environment(path)
    said = ' '.join(str(w.message) for w in caught)
    assert 'obstacle 0' in said and 'obstacle 1' in said and 'Self-intersection' in said
    obstacles = shapely.unary_union(list(env.workspace.obstacles))
    rng = np.random.default_rng(0)
    for outline in json.loads(path.read_text())['obstacles_inner_filled']:
        ring = np.asarray(outline['exterior'], dtype=float)[:-1]
        lo, hi = ring.min(axis=0), ring.max(axis=0)
        points = rng.uniform(lo, hi, size=(5000, 2))
        inside = (_winding(ring, points) != 0) | (_crossings(ring, points) % 2 == 1)
        assert inside.sum() > 1000
        covered = shapely.contains_xy(
            obstacles, points[:, 0], points[:, 1]
        ) | shapely.intersects_xy(obstacles.boundary, points[:, 0], points[:, 1])
        assert covered[inside].all(), (
            f'{(~covered[inside]).sum()} points inside an outline are free'
        )
    # Both halves of the bow-tie are obstacles (a plain buffer(0) keeps one).
    for centre in ([24.0, -22.5], [31.0, -22.5]):
        assert obstacles.contains(shapely.Point(centre))


def test_our_own_yaml_maps_stay_strict(tmp_path):
    bowtie = tmp_path / 'bowtie.yaml'
    bowtie.write_text(
        'bounds: [0, 0, 4, 3]\ngoal: [3, 1, 3.8, 2]\nobstacles:\n  - [[1, 1], [2, 2], [2, 1], '
        '[1, 2]]\n'
    )
    with pytest.raises(MapError, match='invalid polygon'):
        load_map(bowtie)
