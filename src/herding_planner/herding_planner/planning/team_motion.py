"""
Collision checking of straight-line team motions.

The RRT's GetLinearMotion and LastBeforeCollision, paper Algorithm 6.

All herders move at once, each on the straight segment from its position in c0 to
its position in c1, parameterised by s in [0, 1]. A motion is free when every herder
disc stays in the workspace's free space and no two herders come closer than two
robot radii at any s. Positions in metres, arrays (n, 2).

The planner's checks run compiled (compiled_motion.py, exact against the wall edges);
``motion_is_free_reference`` is the same rule through shapely, for the judges.
"""

from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING

from herding_planner.planning import compiled_motion
from herding_planner.planning.workspace import Workspace
import numpy as np

if TYPE_CHECKING:
    from herding_planner.planning.guidance import ClearanceGrid

_NO_GRID = (np.zeros((0, 0)), 0.0, 0.0, 1.0)


@lru_cache(maxsize=32)
def _pairs(n: int) -> tuple[np.ndarray, np.ndarray]:
    return np.triu_indices(n, 1)


def closest_approach(c0: np.ndarray, c1: np.ndarray, s_max: float = 1.0) -> float:
    """Smallest distance between any two herders over s in [0, s_max] [m]."""
    n = len(c0)
    if n < 2:
        return np.inf
    i, j = _pairs(n)
    d0 = c0[i] - c0[j]  # relative position at s = 0
    dv = (c1[i] - c0[i]) - (c1[j] - c0[j])  # its change per unit s
    dv2 = np.einsum('ij,ij->i', dv, dv)
    with np.errstate(invalid='ignore', divide='ignore'):
        s = np.where(dv2 > 0, -np.einsum('ij,ij->i', d0, dv) / dv2, 0.0)
    s = np.clip(s, 0.0, s_max)
    closest = d0 + s[:, None] * dv
    return float(np.sqrt(np.min(np.einsum('ij,ij->i', closest, closest))))


def _grid_arrays(grid: ClearanceGrid | None) -> tuple[np.ndarray, float, float, float]:
    if grid is None:
        return _NO_GRID
    return (
        grid.safe_clearance,
        float(grid.origin[0]),
        float(grid.origin[1]),
        float(grid.resolution),
    )


def _points(c: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(c, dtype=float)


def motion_is_free(
    workspace: Workspace, c0: np.ndarray, c1: np.ndarray, grid: ClearanceGrid | None = None
) -> bool:
    """
    Return whether the whole straight-line team motion c0 -> c1 is collision-free.

    c0 must itself be free (the planner's tree nodes are). Herders that stay put need
    no check. With a :class:`~herding_planner.planning.guidance.ClearanceGrid`, a herder
    whose whole move lies within the safe clearance at its start is free without a wall
    test.
    """
    return bool(
        compiled_motion.motion_free(
            _points(c0), _points(c1), workspace.walls, workspace.robot_radius, *_grid_arrays(grid)
        )
    )


def last_free_configuration(
    workspace: Workspace, c0: np.ndarray, c1: np.ndarray, iterations: int = 8, grid=None
) -> tuple[np.ndarray, float]:
    """
    (c, s): the configuration farthest along c0 -> c1 reachable without collision.

    s = 1 when the whole motion is free, 0 when not even a small step is (c = c0).
    Found by bisection on s, ``iterations`` halvings (s to within 2**-iterations).
    """
    c, s = compiled_motion.last_free(
        _points(c0),
        _points(c1),
        workspace.walls,
        workspace.robot_radius,
        *_grid_arrays(grid),
        iterations,
    )
    return c, float(s)


def configuration_is_free(workspace: Workspace, config: np.ndarray) -> bool:
    """
    Return whether every herder of ``config`` stands in free space and no two robots overlap.

    Compiled; what it admits the shapely test admits too (compiled_motion.SAFETY_FACTOR).
    """
    return bool(
        compiled_motion.configuration_free(
            _points(config), workspace.walls, workspace.region_edges, workspace.robot_radius
        )
    )


def robots_apart(config: np.ndarray, robot_radius: float) -> bool:
    """No two robots of ``config`` overlap (centres at least two radii apart)."""
    return closest_approach(config, config) >= 2.0 * robot_radius


def motion_is_free_reference(workspace: Workspace, c0: np.ndarray, c1: np.ndarray) -> bool:
    """``motion_is_free`` through shapely (no grid, no compiled code): for the judges."""
    if not workspace.segments_free(c0, c1).all():
        return False
    return closest_approach(c0, c1) >= 2.0 * workspace.robot_radius
