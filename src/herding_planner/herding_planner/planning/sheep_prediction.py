"""
How the planner predicts where the sheep are after one step (herding + repulsion).

The paper leaves the prediction open (its authors' code ignored the sheep). Two models:

*Repulsion* (``predict_repelled``; the planner node's ``sheep_prediction:=repulsion``, which
needs the mission's t_R/t_H):

1. herding phase: the sheep stand where they are. Their herding behaviour is not known
   (wandering, escaping, ...); Proposition 2 bounds its worst case, and a flock that is
   not driven by the herders does not follow them by itself;
2. repulsion phase, t_R = (t_R / t_H) x eps_r / v_r: the paper's repulsion rule, eq. (6),
   every sheep at once, as the simulated world moves them (sheep_behaviours.py): away
   from the herders about as near as its nearest at v_R / (1 + exp(-1/d)), d the distance
   to the nearest, never nearer to it, sliding around a sheep closer than ``spacing``
   rather than stopping at it. So a flock of several sheep settles as it does: the first
   to reach the middle of the cage keeps it and the others stay a spacing away, behind
   a cage that has moved on (docs/results/repulsion_prediction.md).

*Carried* (``predict_sheep``; the planner node's default, and the benchmarks' planner, which
has no repulsion phase length):

1. herding phase: every sheep moves with the cage, by the displacement of the
   herders' centroid;
2. repulsion phase: every sheep then moves directly away from its nearest herder,
   never decreasing its distance to the nearest herder (the paper's assumption for
   this phase), for at most ``relaxation`` metres in total, and stops where it would
   come closer than ``spacing`` to another sheep. Where two herders are about equally
   near it moves away from both (along their bisector).

   Step 2 keeps the flock in the middle of its cage, which lets the planner reshape the
   cage around it.

Predictions only steer the search: every step is checked against the sheep's worst case
(Proposition 2), and the running system re-verifies with measured positions. Compiled with
numba: the planner predicts at every tree edge.
"""

from __future__ import annotations

from herding_planner.jit import njit
import numpy as np


def predict_sheep(
    sheep: np.ndarray,
    c0: np.ndarray,
    c1: np.ndarray,
    relaxation: float,
    spacing: float = 0.0,
    iterations: int = 6,
) -> np.ndarray:
    """Predicted sheep positions (m, 2) after the herders move c0 -> c1 and hold still."""
    return _predict(
        *_kernel_arrays(sheep, c0, c1), float(relaxation), float(spacing), int(iterations)
    )


def _kernel_arrays(*arrays) -> tuple[np.ndarray, ...]:
    return tuple(np.ascontiguousarray(a, dtype=float) for a in arrays)


@njit
def _predict(sheep, c0, c1, relaxation, spacing, iterations):
    n, m = c1.shape[0], sheep.shape[0]
    shift_x, shift_y = 0.0, 0.0
    for h in range(n):
        shift_x += c1[h, 0] - c0[h, 0]
        shift_y += c1[h, 1] - c0[h, 1]
    out = np.empty((m, 2))
    for i in range(m):
        out[i, 0] = sheep[i, 0] + shift_x / n
        out[i, 1] = sheep[i, 1] + shift_y / n
    if relaxation <= 0:
        return out
    step = relaxation / iterations
    for i in range(m):
        x0, y0 = out[i, 0], out[i, 1]
        for _ in range(iterations):
            # The nearest and the second nearest herder (the first of equals, as a stable sort).
            first, second = -1, -1
            d_first, d_second = np.inf, np.inf
            for h in range(n):
                d2 = (c1[h, 0] - x0) ** 2 + (c1[h, 1] - y0) ** 2
                if d2 < d_first:
                    second, d_second = first, d_first
                    first, d_first = h, d2
                elif d2 < d_second:
                    second, d_second = h, d2
            near = np.sqrt(d_first)
            if near == 0.0:
                break
            ux, uy = (x0 - c1[first, 0]) / near, (y0 - c1[first, 1]) / near
            if second >= 0 and np.sqrt(d_second) - near < step:
                # Two herders about equally near: away from both.
                d2nd = np.sqrt(d_second)
                ux, uy = ux + (x0 - c1[second, 0]) / d2nd, uy + (y0 - c1[second, 1]) / d2nd
                norm = np.sqrt(ux * ux + uy * uy)
                if norm < 1e-9:
                    break
                ux, uy = ux / norm, uy / norm
            nx, ny = x0 + step * ux, y0 + step * uy
            closer = False
            for h in range(n):
                if (c1[h, 0] - nx) ** 2 + (c1[h, 1] - ny) ** 2 < near * near:
                    closer = True  # it would come closer to a herder: the potential would rise
                    break
            if closer:
                break
            crowded = False
            if spacing > 0:
                for j in range(m):
                    if j != i and np.sqrt((nx - out[j, 0]) ** 2 + (ny - out[j, 1]) ** 2) < spacing:
                        crowded = True
                        break
            if crowded:
                break
            x0, y0 = nx, ny
        out[i, 0], out[i, 1] = x0, y0
    return out


def predict_repelled(
    sheep: np.ndarray,
    c0: np.ndarray,
    c1: np.ndarray,
    repulsion_time: float,
    repulsion_speed: float,
    spacing: float = 0.0,
) -> np.ndarray:
    """
    Predicted sheep positions (m, 2) after the herders move c0 -> c1 and hold still.

    ``repulsion_time``: seconds of repulsion per metre of the largest herder move, (t_R / t_H)
    / v_r [s/m]; ``repulsion_speed``: eq. (6)'s v_R [m/s].
    """
    return _repelled(
        *_kernel_arrays(sheep, c0, c1),
        float(repulsion_time),
        float(repulsion_speed),
        float(spacing),
    )


_TICK = 0.05  # [s] of the repulsion phase per update, as the simulated sheep's
_MAX_TICKS = 40  # a longer phase is updated in as many, longer ticks


@njit
def _repelled(sheep, c0, c1, repulsion_time, repulsion_speed, spacing):
    n, m = c1.shape[0], sheep.shape[0]
    largest = 0.0
    for h in range(n):
        largest = max(largest, np.sqrt((c1[h, 0] - c0[h, 0]) ** 2 + (c1[h, 1] - c0[h, 1]) ** 2))
    out = sheep.copy()
    duration = repulsion_time * largest
    if duration <= 0.0 or m == 0:
        return out
    ticks = min(_MAX_TICKS, max(1, int(np.ceil(duration / _TICK - 1e-9))))
    dt = duration / ticks
    now = sheep.copy()
    for _ in range(ticks):
        moved = False
        for i in range(m):  # a sheep that cannot move keeps its place in ``out``
            if _repel_one(now, i, c1, repulsion_speed * dt, spacing, out):
                moved = True
        if not moved:
            break
        for i in range(m):
            now[i, 0], now[i, 1] = out[i, 0], out[i, 1]
    return out


@njit
def _repel_one(now, i, c1, top_step, spacing, out):
    """Move sheep i of ``now`` by one repulsion tick into ``out``; False if it cannot move."""
    n = c1.shape[0]
    x, y = now[i, 0], now[i, 1]
    near, nearest = np.inf, 0
    for h in range(n):
        d = np.sqrt((x - c1[h, 0]) ** 2 + (y - c1[h, 1]) ** 2)
        if d < near:
            near, nearest = d, h
    if near < 1e-9:
        return False
    step = top_step / (1.0 + np.exp(-1.0 / near))  # eq. (6)
    # Away from every herder about as near as the nearest, else from the nearest alone.
    for candidate in range(2):
        if candidate == 0:
            ux, uy = 0.0, 0.0
            for h in range(n):
                d = np.sqrt((x - c1[h, 0]) ** 2 + (y - c1[h, 1]) ** 2)
                if d <= near + 2.0 * step:
                    ux += (x - c1[h, 0]) / d
                    uy += (y - c1[h, 1]) / d
        else:
            ux, uy = x - c1[nearest, 0], y - c1[nearest, 1]
        norm = np.sqrt(ux * ux + uy * uy)
        if norm < 1e-9:
            continue
        if _try_move(now, i, c1, near, step * ux / norm, step * uy / norm, spacing, out):
            return True
    return False


@njit
def _try_move(now, i, c1, near, vx, vy, spacing, out):
    """
    Move sheep i by (vx, vy), or its slide around the others, or along one axis, into ``out``.

    The first that keeps ``spacing`` from the others (or does not shrink it further) and comes
    no nearer to the nearest herder (at ``near``); False if none does.
    """
    n, m = c1.shape[0], now.shape[0]
    x, y = now[i, 0], now[i, 1]
    # The move without its parts towards the sheep it would come too near.
    sx, sy = vx, vy
    for j in range(m):
        if j == i:
            continue
        tx, ty = now[j, 0] - x, now[j, 1] - y
        distance = np.sqrt(tx * tx + ty * ty)
        if distance > 1e-9 and np.sqrt((tx - vx) ** 2 + (ty - vy) ** 2) < spacing:
            toward = max((sx * tx + sy * ty) / distance, 0.0)
            sx, sy = sx - toward * tx / distance, sy - toward * ty / distance
    for trial in range(4):
        if trial == 0:
            ax, ay = vx, vy
        elif trial == 1:
            ax, ay = sx, sy
        elif trial == 2:
            ax, ay = vx, 0.0
        else:
            ax, ay = 0.0, vy
        if ax == 0.0 and ay == 0.0:
            continue
        nx, ny = x + ax, y + ay
        ok = True
        for j in range(m):
            if j != i:
                before = np.sqrt((now[j, 0] - x) ** 2 + (now[j, 1] - y) ** 2)
                after = np.sqrt((now[j, 0] - nx) ** 2 + (now[j, 1] - ny) ** 2)
                if after < spacing and after < before:
                    ok = False
                    break
        if ok:
            for h in range(n):
                if np.sqrt((nx - c1[h, 0]) ** 2 + (ny - c1[h, 1]) ** 2) < near - 1e-12:
                    ok = False
                    break
        if ok:
            out[i, 0], out[i, 1] = nx, ny
            return True
    return False


KERNELS = (_predict, _repelled, _repel_one, _try_move)


def warm_up() -> None:
    """Compile (or load from numba's cache) this module's kernel."""
    c0 = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    predict_sheep(np.array([[0.3, 0.3]]), c0, c0 + 0.1, 0.1, 0.3)
    predict_repelled(np.array([[0.3, 0.3], [0.6, 0.6]]), c0, c0 + 0.1, 5.0, 0.2, 0.3)
