"""
Compiled (numba) collision tests of straight team motions, exact against the walls.

A herder is a disc of radius r; its centre moves on the segment a -> b. The motion
is free when the segment keeps a distance of at least r from every wall edge (the
edges of the obstacles' union and of the bounds, ``Workspace.walls``) and the start is
free: a segment that never comes within r > 0 of a wall cannot cross one. This is the
exact test (touching counts as free), in floating point with a margin of
``SAFETY_FACTOR - 1`` relative, so that every motion admitted here also passes the
shapely test of ``Workspace`` (the independent judge); the same holds for a herder standing
still (``point_free``). Two herders collide when their centres come closer than 2 r at any
common instant of the motion. Metres throughout.
"""

from __future__ import annotations

from herding_planner.jit import njit
import numpy as np

SAFETY_FACTOR = 1.0 + 1e-9  # the planner keeps r * this from walls; the judge needs r


@njit
def _point_segment_distance2(px, py, ax, ay, bx, by):
    dx, dy = bx - ax, by - ay
    length2 = dx * dx + dy * dy
    t = 0.0
    if length2 > 0.0:
        t = min(1.0, max(0.0, ((px - ax) * dx + (py - ay) * dy) / length2))
    ex, ey = ax + t * dx - px, ay + t * dy - py
    return ex * ex + ey * ey


@njit
def _cross(ax, ay, bx, by, cx, cy):
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


@njit
def segments_distance2(ax, ay, bx, by, cx, cy, dx, dy):
    """Squared distance between the segments a-b and c-d (0 where they cross or touch)."""
    d1, d2 = _cross(ax, ay, bx, by, cx, cy), _cross(ax, ay, bx, by, dx, dy)
    d3, d4 = _cross(cx, cy, dx, dy, ax, ay), _cross(cx, cy, dx, dy, bx, by)
    if ((d1 > 0.0 and d2 < 0.0) or (d1 < 0.0 and d2 > 0.0)) and (
        (d3 > 0.0 and d4 < 0.0) or (d3 < 0.0 and d4 > 0.0)
    ):
        return 0.0
    return min(
        min(
            _point_segment_distance2(ax, ay, cx, cy, dx, dy),
            _point_segment_distance2(bx, by, cx, cy, dx, dy),
        ),
        min(
            _point_segment_distance2(cx, cy, ax, ay, bx, by),
            _point_segment_distance2(dx, dy, ax, ay, bx, by),
        ),
    )


@njit
def segment_clear(ax, ay, bx, by, walls, radius):
    """Return whether the disc of ``radius`` swept along a -> b keeps off every wall (E, 4)."""
    reach = radius * SAFETY_FACTOR
    reach2 = reach * reach
    lox, hix = min(ax, bx) - reach, max(ax, bx) + reach
    loy, hiy = min(ay, by) - reach, max(ay, by) + reach
    for e in range(walls.shape[0]):
        cx, cy, dx, dy = walls[e, 0], walls[e, 1], walls[e, 2], walls[e, 3]
        if max(cx, dx) < lox or min(cx, dx) > hix or max(cy, dy) < loy or min(cy, dy) > hiy:
            continue
        if segments_distance2(ax, ay, bx, by, cx, cy, dx, dy) < reach2:
            return False
    return True


@njit
def point_free(x, y, walls, region_edges, radius):
    """
    Return whether a herder (disc of ``radius``) may stand at (x, y).

    The centre must lie in the region (bounds minus obstacles; ``region_edges`` (E, 4): the edges
    of its boundary rings, for a crossing-number test) and keep ``radius`` from every wall.
    Touching counts as free: with radius 0 a centre on the region's boundary is free.
    """
    reach = radius * SAFETY_FACTOR
    reach2 = reach * reach
    for e in range(walls.shape[0]):
        w = walls[e]
        if _point_segment_distance2(x, y, w[0], w[1], w[2], w[3]) < reach2:
            return False
    inside = False
    for e in range(region_edges.shape[0]):
        edge = region_edges[e]
        ax, ay, bx, by = edge[0], edge[1], edge[2], edge[3]
        if reach == 0.0 and _point_segment_distance2(x, y, ax, ay, bx, by) == 0.0:
            return True
        if (ay > y) != (by > y) and x < ax + (y - ay) * (bx - ax) / (by - ay):
            inside = not inside
    return inside


@njit
def closest_approach(c0, c1, s_max):
    """Smallest distance between any two herders over s in [0, s_max] of c0 -> c1 [m]."""
    n = c0.shape[0]
    best = np.inf
    for i in range(n):
        for j in range(i + 1, n):
            px, py = c0[i, 0] - c0[j, 0], c0[i, 1] - c0[j, 1]
            vx = (c1[i, 0] - c0[i, 0]) - (c1[j, 0] - c0[j, 0])
            vy = (c1[i, 1] - c0[i, 1]) - (c1[j, 1] - c0[j, 1])
            v2 = vx * vx + vy * vy
            s = 0.0
            if v2 > 0.0:
                s = min(max(-(px * vx + py * vy) / v2, 0.0), s_max)
            ex, ey = px + s * vx, py + s * vy
            best = min(best, ex * ex + ey * ey)
    return np.sqrt(best)


@njit
def _safe_clearance(grid, origin_x, origin_y, resolution, x, y):
    i = int(np.rint((x - origin_x) / resolution))
    j = int(np.rint((y - origin_y) / resolution))
    i = min(max(i, 0), grid.shape[0] - 1)
    j = min(max(j, 0), grid.shape[1] - 1)
    return grid[i, j]


@njit
def motion_free(c0, c1, walls, radius, grid, origin_x, origin_y, resolution):
    """
    Return whether the straight team motion c0 -> c1 is free (c0 must be free).

    ``grid``: the ClearanceGrid's safe clearances (a herder whose whole move stays
    within its start's safe clearance needs no wall test), or an empty (0, 0) array.
    """
    use_grid = grid.shape[0] > 0
    for i in range(c0.shape[0]):
        ax, ay, bx, by = c0[i, 0], c0[i, 1], c1[i, 0], c1[i, 1]
        dx, dy = bx - ax, by - ay
        step = np.sqrt(dx * dx + dy * dy)
        if step == 0.0:
            continue
        if use_grid and _safe_clearance(grid, origin_x, origin_y, resolution, ax, ay) >= step:
            continue
        if not segment_clear(ax, ay, bx, by, walls, radius):
            return False
    return closest_approach(c0, c1, 1.0) >= 2.0 * radius


@njit
def last_free(c0, c1, walls, radius, grid, origin_x, origin_y, resolution, iterations):
    """
    (c, s).

    The configuration farthest along c0 -> c1 reachable without collision, by bisection on s to
    within 2 ** -iterations (s = 1: the whole motion is free).
    """
    if motion_free(c0, c1, walls, radius, grid, origin_x, origin_y, resolution):
        return c1.copy(), 1.0
    lo, hi = 0.0, 1.0
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        if motion_free(
            c0, c0 + mid * (c1 - c0), walls, radius, grid, origin_x, origin_y, resolution
        ):
            lo = mid
        else:
            hi = mid
    return c0 + lo * (c1 - c0), lo


@njit
def configuration_free(config, walls, region_edges, radius):
    """Return whether every herder of ``config`` may stand where it is and no two overlap."""
    for i in range(config.shape[0]):
        if not point_free(config[i, 0], config[i, 1], walls, region_edges, radius):
            return False
    return closest_approach(config, config, 0.0) >= 2.0 * radius


KERNELS = (
    segment_clear, point_free, closest_approach, motion_free, last_free, configuration_free
)


def warm_up() -> None:
    """Compile (or load from numba's cache) this module's kernels."""
    c0 = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    walls = np.array([[2.0, -1.0, 2.0, 2.0]])
    empty = np.zeros((0, 0))
    last_free(c0, c0 + 0.5, walls, 0.1, empty, 0.0, 0.0, 0.1, 8)
    last_free(c0, c0 + 0.5, walls, 0.1, np.ones((4, 4)), 0.0, 0.0, 0.1, 8)
    motion_free(c0, c0 + 0.5, walls, 0.1, empty, 0.0, 0.0, 0.1)
    motion_free(c0, c0 + 0.5, walls, 0.1, np.ones((4, 4)), 0.0, 0.0, 0.1)
    point_free(0.5, 0.5, walls, walls, 0.1)
    configuration_free(c0, walls, walls, 0.1)
