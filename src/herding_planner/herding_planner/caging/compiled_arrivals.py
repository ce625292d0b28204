"""
When each herder could stand at each vertex of a cage polygon, compiled with numba.

The inner loop of cage acquisition (Algorithms 1 and 2, cage_acquisition.py): the vertices of K
orientations of a regular k-gon; the straight-line arrival time of every one of n herders at
every vertex, with the workspace's tests of ``Workspace.points_free`` and ``segments_free``
(compiled_motion.py's exact tests, a margin of 1e-9 relative on the safe side): a vertex where
no herder may stand, or a path that would hit a wall, has arrival time inf; and whether some
orientation gives every vertex its own herder in time (a bipartite matching, augmenting paths).
Metres, seconds, radians.
"""

from __future__ import annotations

from herding_planner.jit import njit
from herding_planner.planning.compiled_motion import point_free, segment_clear
import numpy as np


@njit
def polygon_vertices(centre_x, centre_y, radius, orientations, k):
    """Vertices (K, k, 2) of the regular k-gons about the centre at the K orientations [rad]."""
    vertices = np.empty((orientations.shape[0], k, 2))
    for o in range(orientations.shape[0]):
        for j in range(k):
            angle = orientations[o] + 2.0 * np.pi * j / k
            vertices[o, j, 0] = centre_x + radius * np.cos(angle)
            vertices[o, j, 1] = centre_y + radius * np.sin(angle)
    return vertices


@njit
def arrival_times(herders, vertices, speed, t_sheep, walls, region_edges, radius, check_paths):
    """
    Arrival times (K, n, k) [s] of herders (n, 2) at vertices (K, k, 2) at ``speed`` [m/s].

    ``region_edges`` empty: no workspace, every vertex and path is free. ``check_paths``: test
    the straight paths too (a non-convex free region), but only those that arrive by
    ``t_sheep``, the only ones that can matter.
    """
    n_orientations, k = vertices.shape[0], vertices.shape[1]
    n = herders.shape[0]
    times = np.empty((n_orientations, n, k))
    in_workspace = region_edges.shape[0] > 0
    herder_free = np.ones(n, np.bool_)
    if in_workspace and check_paths:
        for i in range(n):
            herder_free[i] = point_free(herders[i, 0], herders[i, 1], walls, region_edges, radius)
    for o in range(n_orientations):
        for j in range(k):
            vx, vy = vertices[o, j, 0], vertices[o, j, 1]
            free = not in_workspace or point_free(vx, vy, walls, region_edges, radius)
            for i in range(n):
                if not free:
                    times[o, i, j] = np.inf
                    continue
                hx, hy = herders[i, 0], herders[i, 1]
                dx, dy = vx - hx, vy - hy
                t = np.sqrt(dx * dx + dy * dy) / speed
                if (
                    in_workspace
                    and check_paths
                    and t <= t_sheep
                    and not (herder_free[i] and segment_clear(hx, hy, vx, vy, walls, radius))
                ):
                    t = np.inf
                times[o, i, j] = t
    return times


@njit
def _perfect_matching_within(times, o, limit):
    """Return whether each vertex j of orientation o has its own herder i by the limit."""
    n, k = times.shape[1], times.shape[2]
    for j in range(k):  # Hall's condition for single vertices: a quick reject
        reachable = False
        for i in range(n):
            if times[o, i, j] <= limit:
                reachable = True
                break
        if not reachable:
            return False
    col_of_row = np.full(n, -1, np.int64)
    row_of_col = np.full(k, -1, np.int64)
    parent = np.empty(k, np.int64)
    seen_row = np.empty(n, np.bool_)
    queue = np.empty(k, np.int64)
    for j in range(k):
        # Breadth-first search for an augmenting path from the unmatched vertex j.
        parent[:] = -1
        parent[j] = j
        seen_row[:] = False
        queue[0] = j
        head, tail = 0, 1
        found_row, found_col = -1, -1
        while head < tail and found_row < 0:
            c = queue[head]
            head += 1
            for r in range(n):
                if seen_row[r] or not times[o, r, c] <= limit:
                    continue
                seen_row[r] = True
                if col_of_row[r] < 0:
                    found_row, found_col = r, c
                    break
                nxt = col_of_row[r]
                if parent[nxt] < 0:
                    parent[nxt] = c
                    queue[tail] = nxt
                    tail += 1
        if found_row < 0:
            return False
        r, c = found_row, found_col
        while True:  # flip the path: each column on it takes the row that led on from it
            previous = row_of_col[c]
            col_of_row[r] = c
            row_of_col[c] = r
            if c == j:
                break
            r, c = previous, parent[c]
    return True


@njit
def some_orientation_within(times, limit):
    """Return whether some orientation of times (K, n, k) has a herder per vertex by ``limit``."""
    for o in range(times.shape[0]):
        if _perfect_matching_within(times, o, limit):
            return True
    return False


KERNELS = (polygon_vertices, arrival_times, some_orientation_within)


def warm_up() -> None:
    """Compile (or load from numba's cache) this module's kernels."""
    herders = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 1.0]])
    vertices = polygon_vertices(0.5, 0.4, 0.3, np.array([0.0, 0.5]), 3)
    walls = np.array([[-1.0, -1.0, 2.0, -1.0], [2.0, -1.0, 2.0, 2.0]])
    arrival_times(herders, vertices, 0.2, 10.0, walls, walls, 0.1, True)
    times = arrival_times(
        herders, vertices, 0.2, 10.0, np.zeros((0, 4)), np.zeros((0, 4)), 0.1, False
    )
    some_orientation_within(times, 10.0)
