"""
The RRT's Extend and AddVertex (paper Algorithms 5-6), compiled with numba.

One call grows the tree from node ``near`` towards a sample by up to ``connect``
discretised actions, each admitted exactly as rrt_caging_planner.py describes: the
team motion up to the last free configuration (compiled_motion.py), Proposition 2 at
full herder speed with the step slack, the sheep prediction (sheep_prediction.py),
the wear floor (keeps_margin), CageVerification of the end configuration with the
margin floor (compiled_cage.py),
and no tree node within epsilon (compiled_tree.py). Random draws come from the
caller's numpy generator, drawn before the call, so one seed gives one tree.

The tree lives in the caller's SearchTree buffers, which must have room for
``connect`` more nodes. Metres throughout.
"""

from __future__ import annotations

from herding_planner.caging.compiled_cage import (
    CAGED,
    CHAIN_LEN,
    DISTANCE,
    min_cage_margin,
    verify_packed,
    WIDTH,
)
from herding_planner.jit import njit
from herding_planner.planning.compiled_motion import last_free
from herding_planner.planning.compiled_tree import any_within, bucket_insert
from herding_planner.planning.sheep_prediction import _predict, _repelled
import numpy as np

# Indices into the ``params`` array of extend().
(
    RHO,
    DIRECTIONS,
    MAGNITUDES,
    STEP_FRACTION,
    STEP_SLACK,
    SPEED_RATIO,
    FLOOR,
    EPSILON,
    RELAXATION,
    SPACING,
    RADIUS,
    ORIGIN_X,
    ORIGIN_Y,
    RESOLUTION,
    SLIDE,
    WEAR_FLOOR,
    REPULSION_TIME,
    REPULSION_SPEED,
) = range(18)
PARAMS = 18
# Progress measures (what the tree's ``progress`` holds) and goal tests.
NO_PROGRESS, PATH_PROGRESS, RELEASE_PROGRESS = 0, 1, 2
GOAL_SHEEP, GOAL_ALL, GOAL_RELEASE = 0, 1, 2


@njit
def max_step(margin, step_fraction, step_slack, speed_ratio):
    """Return the largest herder displacement a step from a node of this margin may use [m]."""
    return step_fraction * max(margin - step_slack, 0.0) / (2.0 + speed_ratio)


@njit
def _delta_d(margin, params):
    return (
        max_step(margin, params[STEP_FRACTION], params[STEP_SLACK], params[SPEED_RATIO])
        / params[MAGNITUDES]
    )


@njit
def best_action(c_near, c_rand, margin, params):
    """
    Return per herder the discretised move closest to c_rand.

    A move of direction k * delta_phi and length m * delta_d.
    """
    directions, magnitudes = params[DIRECTIONS], params[MAGNITUDES]
    delta_d = _delta_d(margin, params)
    out = c_near.copy()
    if delta_d <= 0.0:
        return out
    for i in range(c_near.shape[0]):
        wx, wy = c_rand[i, 0] - c_near[i, 0], c_rand[i, 1] - c_near[i, 1]
        k = np.rint(np.arctan2(wy, wx) / (2 * np.pi / directions))
        m = min(max(np.rint(np.sqrt(wx * wx + wy * wy) / delta_d), 0.0), magnitudes)
        phi = k * 2 * np.pi / directions
        out[i, 0] += m * delta_d * np.cos(phi)
        out[i, 1] += m * delta_d * np.sin(phi)
    return out


@njit
def random_action(c_near, margin, directions_drawn, magnitudes_drawn, params):
    """Return the move given by drawn direction and length indices per herder."""
    delta_d = _delta_d(margin, params)
    out = c_near.copy()
    for i in range(c_near.shape[0]):
        phi = directions_drawn[i] * 2 * np.pi / params[DIRECTIONS]
        out[i, 0] += magnitudes_drawn[i] * delta_d * np.cos(phi)
        out[i, 1] += magnitudes_drawn[i] * delta_d * np.sin(phi)
    return out


@njit
def _cell(origin_x, origin_y, resolution, shape_x, shape_y, x, y):
    i = min(max(int(np.rint((x - origin_x) / resolution)), 0), shape_x - 1)
    j = min(max(int(np.rint((y - origin_y) / resolution)), 0), shape_y - 1)
    return i, j


@njit
def slide(starts, ends, away, wall_near, params):
    """ClearanceGrid.slide: the moves with their components into nearby walls removed."""
    out = ends.copy()
    ox, oy, res = params[ORIGIN_X], params[ORIGIN_Y], params[RESOLUTION]
    for h in range(starts.shape[0]):
        i, j = _cell(ox, oy, res, away.shape[0], away.shape[1], starts[h, 0], starts[h, 1])
        mx, my = ends[h, 0] - starts[h, 0], ends[h, 1] - starts[h, 1]
        ax, ay = away[i, j, 0], away[i, j, 1]
        into = min(mx * ax + my * ay, 0.0)
        if wall_near[i, j] < np.sqrt(mx * mx + my * my) + res:
            out[h, 0] -= into * ax
            out[h, 1] -= into * ay
    return out


@njit
def _free_herders(config, fixed):
    count = 0
    for i in range(fixed.shape[0]):
        if not fixed[i]:
            count += 1
    out = np.empty((count, 2))
    k = 0
    for i in range(fixed.shape[0]):
        if not fixed[i]:
            out[k, 0], out[k, 1] = config[i, 0], config[i, 1]
            k += 1
    return out


@njit
def release_score(config, sheep, fixed):
    """
    How near the free herders are to caging the flock alone.

    Their cage's smallest margin over the sheep (-1 for a sheep in no hole of theirs).
    """
    free = _free_herders(config, fixed)
    if free.shape[0] < 3:
        return -1.0
    status, rows = verify_packed(free, sheep)
    if status != CAGED:
        return -1.0
    score = np.inf
    for s in range(sheep.shape[0]):
        score = min(score, rows[s, DISTANCE] - rows[s, WIDTH] if rows[s, CHAIN_LEN] > 0 else -1.0)
    return score


@njit
def path_progress(sheep, path_points, path_arclength):
    """Arc length of the guidance path's point nearest to the flock's centre [m]."""
    cx, cy = 0.0, 0.0
    for s in range(sheep.shape[0]):
        cx += sheep[s, 0]
        cy += sheep[s, 1]
    cx, cy = cx / sheep.shape[0], cy / sheep.shape[0]
    best, best_k = np.inf, 0
    for k in range(path_points.shape[0]):
        d2 = (path_points[k, 0] - cx) ** 2 + (path_points[k, 1] - cy) ** 2
        if d2 < best:
            best, best_k = d2, k
    return path_arclength[best_k]


@njit
def keeps_margin(c1, f0, margin0, eps_r, params):
    """
    Return whether a step to c1 keeps the wear floor (params[WEAR_FLOOR] > 0).

    The sheep, wherever they run from f0 at v_s in the step's phase at full herder speed, keep
    a margin at c1 of at least the wear floor, or of margin0 if that is lower: a step does not
    wear a thin cage thinner.
    """
    if params[WEAR_FLOOR] <= 0.0:
        return True
    keep = min(margin0, params[WEAR_FLOOR])
    eps_s = params[SPEED_RATIO] * eps_r
    if margin0 - 2.0 * eps_r - eps_s >= keep:
        return True  # Proposition 2's bound on the margin at c1 already keeps it: no verification
    caged, worst = min_cage_margin(c1, f0)
    return caged and worst - eps_s >= keep


@njit
def admit(
    configs,
    heads,
    following,
    bucket_shape,
    c0,
    f0,
    margin0,
    target,
    fixed,
    walls,
    safe_grid,
    params,
):
    """Run AddVertex (Algorithm 6) for the edge c0 -> target: (ok, c1, f1, margin at c1)."""
    target = target.copy()
    for i in range(fixed.shape[0]):
        if fixed[i]:
            target[i, 0], target[i, 1] = c0[i, 0], c0[i, 1]
    c1, _ = last_free(
        c0,
        target,
        walls,
        params[RADIUS],
        safe_grid,
        params[ORIGIN_X],
        params[ORIGIN_Y],
        params[RESOLUTION],
        8,
    )  # LastBeforeCollision
    eps_r = largest_displacement(c0, c1)
    if eps_r <= 0.0:
        return False, c1, f0, 0.0
    ok, f1, margin = safe_caging_end(c0, f0, margin0, c1, eps_r, params)
    if not ok:
        return False, c1, f1, 0.0
    if any_within(heads, following, bucket_shape, configs, c1, params[EPSILON]):
        return False, c1, f1, 0.0
    return True, c1, f1, margin


@njit
def largest_displacement(c0, c1):
    """eps_r: the largest herder displacement of the move c0 -> c1 [m]."""
    eps_r = 0.0
    for i in range(c0.shape[0]):
        dx, dy = c1[i, 0] - c0[i, 0], c1[i, 1] - c0[i, 1]
        eps_r = max(eps_r, np.sqrt(dx * dx + dy * dy))
    return eps_r


@njit
def safe_caging_end(c0, f0, margin0, c1, eps_r, params):
    """
    (ok, sheep at c1, margin at c1) of a collision-free move c0 -> c1 with eps_r > 0.

    AreSafelyConnected (Proposition 2 at full herder speed, with the step slack, strict), the
    wear floor, the sheep predicted at c1, and CageVerification of c1 with the margin floor (a
    configuration the kernel leaves to gudhi, margin -inf, counts as no cage).
    """
    if not (margin0 - params[STEP_SLACK] > params[SPEED_RATIO] * eps_r + 2.0 * eps_r):
        return False, f0, 0.0
    if not keeps_margin(c1, f0, margin0, eps_r, params):
        return False, f0, 0.0
    if params[REPULSION_TIME] > 0.0:
        f1 = _repelled(
            f0, c0, c1, params[REPULSION_TIME], params[REPULSION_SPEED], params[SPACING]
        )
    else:
        f1 = _predict(f0, c0, c1, params[RELAXATION], params[SPACING], 6)
    caged, margin = min_cage_margin(c1, f1)
    if not caged or margin < params[FLOOR]:
        return False, f1, 0.0
    return True, f1, margin


@njit
def _inside_polygon(edges, x, y):
    """Return whether (x, y) is inside the polygon of ring edges (E, 4), or on its boundary."""
    inside = False
    for e in range(edges.shape[0]):
        ax, ay, bx, by = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
        if (ay > y) != (by > y) and x < ax + (y - ay) * (bx - ax) / (by - ay):
            inside = not inside
    if inside:
        return True
    for e in range(edges.shape[0]):
        dx, dy = edges[e, 2] - edges[e, 0], edges[e, 3] - edges[e, 1]
        length2 = dx * dx + dy * dy
        t = (
            0.0
            if length2 == 0
            else min(1.0, max(0.0, ((x - edges[e, 0]) * dx + (y - edges[e, 1]) * dy) / length2))
        )
        ex, ey = edges[e, 0] + t * dx - x, edges[e, 1] + t * dy - y
        if ex * ex + ey * ey <= 1e-24 * (1.0 + x * x + y * y):
            return True
    return False


@njit
def _all_inside(edges, points):
    for i in range(points.shape[0]):
        if not _inside_polygon(edges, points[i, 0], points[i, 1]):
            return False
    return True


@njit
def maybe_goal(config, sheep, progress, goal_edges, goal_kind, floor):
    """
    Whether a node may have reached the goal (the planner confirms it).

    Its sheep in the goal region (GOAL_SHEEP), its herders too (GOAL_ALL), or the free herders
    caging the flock alone at the floor's margin (GOAL_RELEASE).
    """
    if goal_kind == GOAL_RELEASE:
        return progress >= floor
    if not _all_inside(goal_edges, sheep):
        return False
    return goal_kind == GOAL_SHEEP or _all_inside(goal_edges, config)


@njit
def extend(
    configs,
    sheep,
    parent,
    margins,
    progress,
    heads,
    following,
    bucket_shape,
    size,
    near,
    c_rand,
    uniforms,
    directions_drawn,
    magnitudes_drawn,
    fixed,
    walls,
    safe_grid,
    away,
    wall_near,
    path_points,
    path_arclength,
    progress_kind,
    goal_edges,
    goal_kind,
    params,
):
    """
    Extend (Algorithm 5) from ``near`` towards ``c_rand`` by up to len(uniforms) actions.

    Step k takes a random action when uniforms[k] < rho (directions_drawn[k],
    magnitudes_drawn[k]), else the best one; a guided search (params[SLIDE]) lets herders
    blocked by a wall slide along it. Stops at a node that may be in the goal
    (``maybe_goal``). Returns (new tree size, that node or -1).
    """
    for step in range(uniforms.shape[0]):
        c_near = configs[near]
        margin = margins[near]
        if uniforms[step] < params[RHO]:
            target = random_action(
                c_near, margin, directions_drawn[step], magnitudes_drawn[step], params
            )
        else:
            target = best_action(c_near, c_rand, margin, params)
        ok, c1, f1, m1 = admit(
            configs,
            heads,
            following,
            bucket_shape,
            c_near,
            sheep[near],
            margin,
            target,
            fixed,
            walls,
            safe_grid,
            params,
        )
        if not ok and params[SLIDE] > 0.0:
            ok, c1, f1, m1 = admit(
                configs,
                heads,
                following,
                bucket_shape,
                c_near,
                sheep[near],
                margin,
                slide(c_near, target, away, wall_near, params),
                fixed,
                walls,
                safe_grid,
                params,
            )
        if not ok:
            break
        configs[size] = c1
        sheep[size] = f1
        parent[size] = near
        margins[size] = m1
        bucket_insert(heads, following, bucket_shape, configs, size)
        if progress_kind == PATH_PROGRESS:
            progress[size] = path_progress(f1, path_points, path_arclength)
        elif progress_kind == RELEASE_PROGRESS:
            progress[size] = release_score(c1, f1, fixed)
        else:
            progress[size] = 0.0
        near = size
        size += 1
        if maybe_goal(c1, f1, progress[near], goal_edges, goal_kind, params[FLOOR]):
            return size, near
    return size, -1


KERNELS = (extend, admit, keeps_margin, safe_caging_end, largest_displacement)


def warm_up() -> None:
    """Compile (or load from numba's cache) this module's kernels."""
    n, m, connect = 4, 1, 2
    angles = np.arange(n) * np.pi / 2
    start = np.c_[np.cos(angles), np.sin(angles)]
    configs, sheep = np.zeros((8, n, 2)), np.zeros((8, m, 2))
    configs[0], sheep[0] = start, 0.1
    margins = np.array([0.5] + [0.0] * 7)
    params = np.zeros(PARAMS)
    params[RHO], params[DIRECTIONS], params[MAGNITUDES], params[STEP_FRACTION] = 0.05, 16, 4, 0.9
    params[RADIUS], params[RESOLUTION], params[SLIDE] = 0.1, 0.1, 1.0
    heads, following = np.full(4, -1, np.int64), np.full(8, -1, np.int64)
    shape = np.array([-2.0, -2.0, 2.0, 2.0, 2.0])
    # What the planner calls from Python besides the search.
    max_step(0.5, 0.9, 0.0, 0.4)
    release_score(start, sheep[0], np.zeros(n, np.bool_))
    path_progress(sheep[0], np.zeros((2, 2)), np.zeros(2))
    keeps_margin(start, sheep[0], 0.5, 0.01, params)
    extend(
        configs,
        sheep,
        np.zeros(8, np.int64),
        margins,
        np.zeros(8),
        heads,
        following,
        shape,
        1,
        0,
        start + 0.2,
        np.zeros(connect),
        np.zeros((connect, n), np.int64),
        np.zeros((connect, n), np.int64),
        np.zeros(n, np.bool_),
        np.array([[3.0, -3.0, 3.0, 3.0]]),
        np.ones((4, 4)),
        np.zeros((4, 4, 2)),
        np.ones((4, 4)),
        np.zeros((2, 2)),
        np.zeros(2),
        PATH_PROGRESS,
        np.array([[5.0, 5.0, 6.0, 5.0]]),
        GOAL_SHEEP,
        params,
    )
