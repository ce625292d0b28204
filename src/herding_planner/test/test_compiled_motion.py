"""The planner's compiled motion and tree kernels against shapely and brute force."""

from herding_planner.planning import compiled_motion
from herding_planner.planning.compiled_tree import nearest_by_herder_distances
from herding_planner.planning.guidance import ClearanceGrid
from herding_planner.planning.maps import shipped_map
from herding_planner.planning.rrt_tree import SearchTree
from herding_planner.planning.team_motion import (
    configuration_is_free,
    last_free_configuration,
    motion_is_free,
    motion_is_free_reference,
    robots_apart,
)
import numpy as np
import pytest
import shapely

MAPS = ('lab_clutter', 'lab_narrow_passage', 'lab_corridor')


def random_free_points(workspace, count, rng):
    xmin, ymin, xmax, ymax = workspace.extent
    points = rng.uniform([xmin, ymin], [xmax, ymax], (4 * count, 2))
    return points[workspace.points_free(points)][:count]


@pytest.mark.parametrize('name', MAPS)
def test_a_segment_is_clear_exactly_when_shapely_says_so(name):
    workspace = shipped_map(name).workspace
    rng = np.random.default_rng(3)
    starts = random_free_points(workspace, 3000, rng)
    ends = starts + rng.normal(0.0, 0.4, starts.shape)
    r = workspace.robot_radius
    compiled = np.array(
        [
            compiled_motion.segment_clear(a[0], a[1], b[0], b[1], workspace.walls, r)
            for a, b in zip(starts, ends)
        ]
    )
    reference = workspace.segments_free(starts, ends)
    lines = shapely.linestrings(np.stack([starts, ends], axis=1))
    clearance = shapely.distance(workspace._wall_lines, lines)
    # The kernel keeps 1e-9 r more than the judge: it may refuse only within that band.
    band = (clearance >= r) & (clearance < r * compiled_motion.SAFETY_FACTOR)
    assert not (compiled & ~reference).any()
    assert not (~compiled & reference & ~band).any()
    assert compiled.sum() > 100 and (~compiled).sum() > 100


def test_a_disc_may_touch_a_wall_but_not_cross_it():
    workspace = shipped_map('lab_small').workspace  # bounds (0, 0)-(4, 3), r = 0.12
    r = workspace.robot_radius

    def clear(a, b):
        return compiled_motion.segment_clear(a[0], a[1], b[0], b[1], workspace.walls, r)

    assert clear((1.0, 1.0), (1.0, 3.0 - 1.001 * r))
    assert not clear((1.0, 1.0), (1.0, 3.0 - 0.999 * r))
    assert not clear((1.0, 1.0), (1.0, 5.0))  # through the wall and out


@pytest.mark.parametrize('name', MAPS + ('lab_small',))
def test_a_point_is_free_exactly_when_shapely_says_so(name):
    workspace = shipped_map(name).workspace
    rng = np.random.default_rng(5)
    xmin, ymin, xmax, ymax = workspace.extent
    points = rng.uniform([xmin - 0.5, ymin - 0.5], [xmax + 0.5, ymax + 0.5], (5000, 2))
    r = workspace.robot_radius
    compiled = np.array(
        [
            compiled_motion.point_free(x, y, workspace.walls, workspace.region_edges, r)
            for x, y in points
        ]
    )
    reference = workspace.points_free(points)
    clearance = shapely.distance(workspace._wall_lines, shapely.points(points))
    band = (clearance >= r) & (clearance < r * compiled_motion.SAFETY_FACTOR)
    assert not (compiled & ~reference).any()
    assert not (~compiled & reference & ~band).any()
    assert compiled.sum() > 500 and (~compiled).sum() > 500


def test_a_point_on_a_wall_is_free_only_for_a_point_herder():
    workspace = shipped_map('lab_small').workspace  # bounds (0, 0)-(4, 3)
    walls, region = workspace.walls, workspace.region_edges
    assert compiled_motion.point_free(4.0, 1.0, walls, region, 0.0)
    assert not compiled_motion.point_free(4.0 + 1e-9, 1.0, walls, region, 0.0)
    assert not compiled_motion.point_free(4.0, 1.0, walls, region, 0.12)


@pytest.mark.parametrize('name', MAPS)
def test_team_motions_admitted_by_the_kernels_pass_the_judge(name):
    herding_map = shipped_map(name)
    workspace, grid = herding_map.workspace, ClearanceGrid(herding_map.workspace)
    rng = np.random.default_rng(11)
    admitted = refused = 0
    for _ in range(400):
        centre = random_free_points(workspace, 1, rng)[0]
        angles = np.arange(6) * np.pi / 3
        c0 = centre + 0.5 * np.c_[np.cos(angles), np.sin(angles)]
        if not workspace.points_free(c0).all():
            continue
        c1 = c0 + rng.normal(0.0, 0.3, c0.shape)
        free = motion_is_free(workspace, c0, c1, grid)
        assert free == motion_is_free(workspace, c0, c1)  # the grid only skips work
        if free:
            admitted += 1
            assert motion_is_free_reference(workspace, c0, c1)
        else:
            refused += 1
            c, s = last_free_configuration(workspace, c0, c1, grid=grid)
            assert 0.0 <= s < 1.0 and motion_is_free_reference(workspace, c0, c)
    assert admitted > 20 and refused > 20


def test_herders_may_not_pass_through_each_other():
    workspace = shipped_map('lab_empty').workspace
    c0 = np.array([[2.0, 2.0], [3.0, 2.0], [2.5, 3.0]])
    swap = c0[[1, 0, 2]]
    assert not motion_is_free(workspace, c0, swap)
    assert not motion_is_free_reference(workspace, c0, swap)
    assert motion_is_free(workspace, c0, c0 + 0.3)


def test_nearest_node_over_buckets_is_the_brute_force_one():
    rng = np.random.default_rng(5)
    tree = SearchTree(6, 1, (0.0, 0.0, 8.0, 5.0), 0.02)
    base = rng.uniform([0, 0], [8, 5], (6, 2))
    for _ in range(3000):
        config = np.clip(base + rng.normal(0, 0.5, (6, 2)) + rng.normal(0, 1, 2), 0, [8, 5])
        tree.add(config, np.zeros((1, 2)), -1, 0.1, 0.0)
    for q in range(1000):
        if q % 2:  # anywhere, also off the map
            query = rng.uniform(-1.0, 9.0, (6, 2))
        else:  # near a node
            query = tree.configs[rng.integers(tree.size)] + rng.normal(0, 0.02, (6, 2))
        k, distance = tree.nearest(query)
        brute_force = np.linalg.norm(
            (tree.configs[: tree.size] - query).reshape(tree.size, -1), axis=1
        )
        assert (k, distance) == (
            int(np.argmin(brute_force)),
            pytest.approx(brute_force.min(), rel=1e-12),
        )
        assert tree.any_within(query, distance * 1.0001) and not tree.any_within(
            query, distance * 0.9999
        )


def test_the_nearest_node_by_herder_distances_is_the_brute_force_one():
    rng = np.random.default_rng(11)
    configs = rng.uniform(0.0, 10.0, (500, 5, 2))
    for _ in range(200):
        query = rng.uniform(0.0, 10.0, (5, 2))
        size = int(rng.integers(1, 501))
        brute_force = np.linalg.norm(configs[:size] - query, axis=2).sum(axis=1)
        k = nearest_by_herder_distances(configs, size, query)
        assert brute_force[k] == pytest.approx(brute_force.min(), rel=1e-12)


@pytest.mark.parametrize('name', MAPS)
def test_a_configuration_is_free_exactly_when_shapely_and_the_spacing_say_so(name):
    workspace = shipped_map(name).workspace
    rng = np.random.default_rng(13)
    xmin, ymin, xmax, ymax = workspace.extent
    for _ in range(2000):
        config = rng.uniform([xmin, ymin], [xmax, ymax], (4, 2))
        if rng.uniform() < 0.3:  # two herders about touching
            config[1] = config[0] + rng.normal(0.0, 2.0 * workspace.robot_radius, 2)
        expected = bool(workspace.points_free(config).all()) and robots_apart(
            config, workspace.robot_radius
        )
        assert configuration_is_free(workspace, config) == expected
