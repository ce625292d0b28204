"""
The free-space test is conservative.

No free position is closer than the robot radius to an obstacle or to the bounds, also at obstacle
corners, where grown polygons round off.
"""

from herding_planner.planning.compiled_guidance import grid_dijkstra
from herding_planner.planning.maps import shipped_map
from herding_planner.planning.workspace import Workspace
import numpy as np
import pytest
from scipy import sparse
from scipy.sparse.csgraph import dijkstra
import shapely
from shapely.geometry import box, Polygon


def _boundary_points(workspace: Workspace, spacing: float = 0.002) -> np.ndarray:
    """Points along the free space's edge, every ``spacing`` m: the closest a centre may come."""
    edge = workspace.free.boundary
    distances = np.arange(0.0, edge.length, spacing)
    return shapely.get_coordinates(shapely.line_interpolate_point(edge, distances))


def _clearance(workspace: Workspace, points: np.ndarray) -> np.ndarray:
    walls = workspace.bounds.exterior
    solid = shapely.union_all(list(workspace.obstacles)) if workspace.obstacles else None
    out = []
    for x, y in points:
        p = shapely.Point(x, y)
        d = p.distance(walls)
        if solid is not None:
            d = min(d, p.distance(solid))
        out.append(d)
    return np.array(out)


def test_no_free_position_is_closer_than_the_radius_to_a_corner():
    # Convex and reflex corners, acute ones among them, and a rotated square.
    triangle = Polygon([(1.0, 1.0), (1.6, 1.1), (1.2, 1.5)])
    diamond = shapely.affinity.rotate(box(2.5, 0.5, 3.0, 1.0), 30)
    notch = Polygon(
        [(0, 0), (4, 0), (4, 3), (2, 3), (2, 2), (1.8, 2), (1.8, 3), (0, 3)]
    )  # bounds with reflex corners
    workspace = Workspace(notch, (triangle, diamond), robot_radius=0.12)
    points = _boundary_points(workspace)
    assert len(points) > 1000
    clearance = _clearance(workspace, points)
    assert clearance.min() >= 0.12 - 1e-9, (
        f'{0.12 - clearance.min():.2e} m inside the robot radius'
    )
    # ... and conservative by no more than the rounding allowance on straight edges.
    assert np.median(clearance) < 0.12 + 4e-4


def test_the_shipped_maps_keep_the_radius_everywhere():
    for name in ('lab_narrow_passage', 'lab_clutter'):
        workspace = shipped_map(name).workspace
        clearance = _clearance(workspace, _boundary_points(workspace, spacing=0.01))
        assert clearance.min() >= workspace.robot_radius - 1e-9, name


def test_random_obstacles_of_every_corner_angle_keep_the_radius():
    rng = np.random.default_rng(1)
    obstacles = []
    for k in range(12):
        centre = np.array([0.6 + 0.6 * (k % 6), 0.8 + 1.4 * (k // 6)])
        angles = np.sort(rng.uniform(0, 2 * np.pi, 3 + k % 4))
        radii = rng.uniform(0.05, 0.25, len(angles))
        outline = centre + np.c_[radii * np.cos(angles), radii * np.sin(angles)]
        polygon = Polygon(outline)
        if polygon.is_valid:
            obstacles.append(polygon)
    workspace = Workspace(box(0, 0, 4.2, 3.2), tuple(obstacles), robot_radius=0.12)
    clearance = _clearance(workspace, _boundary_points(workspace, spacing=0.003))
    assert clearance.min() >= 0.12 - 1e-9


def _assert_quick_accept_is_free(workspace: Workspace, samples: int, seed: int) -> int:
    """
    Discs of the guidance grid's safe clearance about random points lie in the free space.

    How many were checked.
    """
    from herding_planner.planning.guidance import ClearanceGrid

    grid = ClearanceGrid(workspace)
    rng = np.random.default_rng(seed)
    xmin, ymin, xmax, ymax = workspace.extent
    centres = rng.uniform([xmin, ymin], [xmax, ymax], size=(samples, 2))
    safe = grid.safe_clearance_at(centres)
    centres, safe = centres[safe > 0], safe[safe > 0]
    angles = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    rim = (
        centres[:, None, :] + safe[:, None, None] * np.stack([np.cos(angles), np.sin(angles)], -1)
    ).reshape(-1, 2)
    assert workspace.points_free(rim).all()
    return len(centres)


def test_the_guidance_grid_quick_accept_stays_inside_the_conservative_free_space():
    assert _assert_quick_accept_is_free(shipped_map('lab_clutter').workspace, 4000, seed=2) > 1000


def test_the_quick_accept_holds_on_a_benchmark_environment_with_coarse_cells():
    import pathlib

    from herding_planner.planning.maps import load_benchmark_environment

    envs = pathlib.Path(__file__).resolve().parents[4] / 'shared' / 'envs'
    workspace = load_benchmark_environment(envs / 'random_polygons_really_planar.json').workspace
    assert _assert_quick_accept_is_free(workspace, 3000, seed=3) > 1000


@pytest.mark.parametrize('seed', range(6))
def test_the_compiled_grid_dijkstra_finds_scipys_shortest_costs(seed):
    # The guidance path's search (compiled_guidance.grid_dijkstra) against scipy's Dijkstra
    # on the same 8-connected graph of random usable cells and penalties.
    rng = np.random.default_rng(seed)
    nx, ny = 30, 23
    usable = rng.random((nx, ny)) > 0.25
    usable[0, 0] = True
    penalty = rng.uniform(1.0, 5.0, (nx, ny))
    index = -np.ones((nx, ny), dtype=np.int64)
    index[usable] = np.arange(usable.sum())
    rows, cols, weights = [], [], []
    for i, j in np.argwhere(usable):
        for di, dj in ((1, 0), (0, 1), (1, 1), (1, -1)):
            a, b = i + di, j + dj
            if 0 <= a < nx and 0 <= b < ny and usable[a, b]:
                w = 0.1 * np.hypot(di, dj) * 0.5 * (penalty[i, j] + penalty[a, b])
                rows += [index[i, j], index[a, b]]
                cols += [index[a, b], index[i, j]]
                weights += [w, w]
    graph = sparse.csr_matrix((weights, (rows, cols)), shape=(usable.sum(),) * 2)
    expected = dijkstra(graph, indices=0)
    everywhere = np.zeros((nx, ny), dtype=bool)  # no early stop: every cell settles
    cost, predecessor = grid_dijkstra(usable, penalty, 0.1, 0, 0, everywhere)
    assert np.allclose(cost[usable], expected, rtol=1e-12, atol=0.0, equal_nan=False)
    assert np.all(np.isinf(cost[~usable]))
    # Every predecessor is a neighbour on a shortest path to the cell.
    for cell in np.flatnonzero(np.isfinite(cost) & (predecessor >= 0)):
        p = predecessor.flat[cell]
        (i, j), (a, b) = divmod(cell, ny), divmod(p, ny)
        assert max(abs(i - a), abs(j - b)) == 1
        step = 0.1 * np.hypot(i - a, j - b) * 0.5 * (penalty[i, j] + penalty[a, b])
        assert cost.flat[cell] == pytest.approx(cost.flat[p] + step, rel=1e-12)
    # With goal cells the search may stop early, but their costs are final.
    goal = np.zeros((nx, ny), dtype=bool)
    goal[nx // 2:, ny // 2:] = True
    early, _ = grid_dijkstra(usable, penalty, 0.1, 0, 0, goal)
    reached = goal & usable & np.isfinite(cost)
    assert np.allclose(early[reached], cost[reached], rtol=1e-12, atol=0.0)
