"""
Guidance for the caging planner: clearance of the free space and a path for the flock.

A grid over the workspace holds, per cell, the clearance: how far a herder's centre
there is from the nearest obstacle or wall (the free space already accounts for the
herder's radius). A shortest path for the flock's centre from the start to the goal
region runs through cells with at least ``min_clearance`` and is charged extra where
the clearance is below ``preferred_clearance``, so that it keeps to the middle of
passages. The planner uses the path only to choose where to sample; every tree edge
still passes the caging and safety checks. Lengths in metres.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import weakref

from herding_planner.planning.compiled_guidance import grid_dijkstra
from herding_planner.planning.workspace import Workspace
import numpy as np
from numpy.typing import ArrayLike
from scipy import ndimage
from scipy.spatial import cKDTree
import shapely
from shapely.geometry import Polygon


class ClearanceGrid:
    """Clearance [m] of herder centres on a regular grid over the workspace."""

    def __init__(self, workspace: Workspace, cells_across: int = 200):
        xmin, ymin, xmax, ymax = workspace.extent
        self.resolution = max(xmax - xmin, ymax - ymin) / cells_across
        if workspace.robot_radius > 0:
            # The safe bound below needs the robot radius to be at least half a cell diagonal.
            self.resolution = min(self.resolution, np.sqrt(2.0) * workspace.robot_radius)
        self.origin = np.array([xmin, ymin])
        self.shape = (
            int(np.ceil((xmax - xmin) / self.resolution)) + 1,
            int(np.ceil((ymax - ymin) / self.resolution)) + 1,
        )
        xs = xmin + np.arange(self.shape[0]) * self.resolution
        ys = ymin + np.arange(self.shape[1]) * self.resolution
        gx, gy = np.meshgrid(xs, ys, indexing='ij')
        self.free = shapely.intersects_xy(workspace.free, gx, gy)
        # Distance to the nearest blocked cell centre, less half a cell: an estimate,
        # for shaping cages and the flock's path...
        distance = ndimage.distance_transform_edt(self.free) * self.resolution
        self.clearance = np.where(
            self.free, np.maximum(distance - 0.5 * self.resolution, 0.0), 0.0
        )
        # ...and a safe bound for collision checks. The blocked region (obstacles and walls
        # grown by the robot radius) holds a disc of at least half a cell diagonal (rho)
        # tangent at each point of its edge, so its edge lies within 2 rho of a blocked
        # cell centre; a query point lies within rho of its cell's centre. So a disc of
        # radius safe_clearance_at(p) = distance - 3 rho about p is free. (Half a diagonal
        # less, the bound this had, let moves past rounded corners by up to 3 mm.)
        rho = 0.5 * np.sqrt(2.0) * self.resolution
        self.safe_clearance = np.where(self.free, np.maximum(distance - 3.0 * rho, 0.0), 0.0)
        # Where a move counts as nearing a wall, for sliding along it (a sampling heuristic;
        # compiled_extension.slide), and which way is away from the nearest wall.
        self.wall_near = np.where(self.free, np.maximum(distance - 2.0 * rho, 0.0), 0.0)
        gx, gy = np.gradient(self.clearance)
        norm = np.hypot(gx, gy)
        with np.errstate(invalid='ignore', divide='ignore'):
            self.away = np.where(
                norm[..., None] > 0, np.stack([gx, gy], axis=-1) / norm[..., None], 0.0
            )

    def cell(self, points: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        ij = np.rint(
            (np.asarray(points, dtype=float).reshape(-1, 2) - self.origin) / self.resolution
        ).astype(int)
        return (np.clip(ij[:, 0], 0, self.shape[0] - 1), np.clip(ij[:, 1], 0, self.shape[1] - 1))

    def clearance_at(self, points: ArrayLike) -> np.ndarray:
        """Estimated clearance [m] at each point (nearest cell)."""
        return self.clearance[self.cell(points)]

    def safe_clearance_at(self, points: ArrayLike) -> np.ndarray:
        """Return a clearance [m] per point such that the disc of that radius about it is free."""
        return self.safe_clearance[self.cell(points)]

    def centre_of(self, i: np.ndarray, j: np.ndarray) -> np.ndarray:
        return self.origin + np.stack([i, j], axis=-1) * self.resolution


@dataclass(frozen=True)
class GuidancePath:
    points: np.ndarray  # (L, 2) from the start to inside the goal [m]
    arclength: np.ndarray  # (L,) [m]
    clearance: np.ndarray  # (L,) clearance along the path [m]
    _tree: cKDTree = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, '_tree', cKDTree(self.points))

    @property
    def length(self) -> float:
        return float(self.arclength[-1])

    def progress(self, points: ArrayLike) -> np.ndarray:
        """Arc length [m] of the path point nearest to each point."""
        _, index = self._tree.query(np.asarray(points, dtype=float).reshape(-1, 2))
        return self.arclength[index]

    def at(self, s: float) -> tuple[np.ndarray, np.ndarray, float]:
        """(point, unit direction, clearance) at arc length s (clamped to the path)."""
        s = float(np.clip(s, 0.0, self.length))
        k = int(np.clip(np.searchsorted(self.arclength, s), 1, len(self.points) - 1))
        a, b = self.points[k - 1], self.points[k]
        span = self.arclength[k] - self.arclength[k - 1]
        t = 0.0 if span == 0 else (s - self.arclength[k - 1]) / span
        direction = b - a
        norm = np.linalg.norm(direction)
        return (
            a + t * direction,
            direction / norm if norm > 0 else np.array([1.0, 0.0]),
            float(min(self.clearance[k - 1], self.clearance[k])),
        )


_GRIDS: weakref.WeakKeyDictionary[Workspace, ClearanceGrid] = weakref.WeakKeyDictionary()


def clearance_grid(workspace: Workspace) -> ClearanceGrid:
    """
    Return the workspace's ClearanceGrid at the default resolution, made once per workspace.

    Nothing changes a grid once made, and equal workspaces have equal grids: every planner of a
    map (a campaign's runs, the planner node's attempts) shares one while the workspace lives.
    """
    grid = _GRIDS.get(workspace)
    if grid is None:
        grid = _GRIDS[workspace] = ClearanceGrid(workspace)
    return grid


def guidance_path(
    grid: ClearanceGrid,
    start: ArrayLike,
    goal: Polygon,
    min_clearance: float,
    preferred_clearance: float,
) -> GuidancePath | None:
    """Clearance-weighted shortest path from ``start`` to the goal, or None if there is none."""
    ok = grid.free & (grid.clearance >= min_clearance)
    if not ok.any():
        return None
    # Moving into a cell costs its distance times a penalty where it is narrow.
    penalty = preferred_clearance / np.clip(
        grid.clearance, max(min_clearance, 1e-3 * preferred_clearance), preferred_clearance
    )
    si, sj = grid.cell(start)
    if not ok[si[0], sj[0]]:
        # Start from the nearest usable cell (the flock may start where the cage is tight).
        cand = np.argwhere(ok)
        nearest = cand[np.argmin(np.hypot(cand[:, 0] - si[0], cand[:, 1] - sj[0]))]
        si, sj = nearest[:1], nearest[1:]
    in_goal = np.zeros(grid.shape, dtype=bool)
    cells = np.argwhere(ok)
    centres = grid.centre_of(cells[:, 0], cells[:, 1])
    in_goal[ok] = shapely.intersects_xy(goal, centres[:, 0], centres[:, 1])
    cost, predecessor = grid_dijkstra(
        ok, penalty, float(grid.resolution), int(si[0]), int(sj[0]), in_goal
    )
    reachable = in_goal & np.isfinite(cost)
    if not reachable.any():
        return None
    # Aim deep into the goal: the reachable goal cell farthest from obstacles and from
    # the goal's own edge (capped at the preferred clearance), then the nearest.
    gi, gj = np.nonzero(reachable)
    goal_centres = grid.centre_of(gi, gj)
    inside = shapely.distance(goal.boundary, shapely.points(goal_centres))
    depth = np.minimum(np.minimum(grid.clearance[gi, gj], inside), preferred_clearance)
    best = int(np.lexsort((cost[gi, gj], -depth))[0])
    chain = [int(gi[best]) * grid.shape[1] + int(gj[best])]
    while predecessor.flat[chain[-1]] >= 0:
        chain.append(int(predecessor.flat[chain[-1]]))
    chain.reverse()
    chain_i, chain_j = np.divmod(np.array(chain), grid.shape[1])
    points = grid.centre_of(chain_i, chain_j)
    points[0] = np.asarray(start, dtype=float).reshape(2)
    arclength = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    return GuidancePath(points, arclength, grid.clearance_at(points))
