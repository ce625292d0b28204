"""
How the planner predicts where the sheep are after one step (herding + repulsion).

The paper leaves the prediction open (its authors' code ignored the sheep). Ours:

1. herding phase: every sheep moves with the cage, by the displacement of the
   herders' centroid;
2. repulsion phase: a sheep moves directly away from its nearest herder, never
   decreasing its distance to the nearest herder (the paper's assumption for this
   phase), for at most ``relaxation`` metres in total; where two herders are about
   equally near it moves away from both (along their bisector). The sheep farthest
   from the herders moves first, as if alone, and the others go with it; then each
   of them moves on as far as it can without coming closer than ``spacing`` to another
   sheep.

Step 2 is what makes a flock settle in the middle of its cage, which is what lets the
planner reshape the cage around it: one sheep in the middle, the others a spacing
from it, as the repulsion rule leaves them (a flock centred in its cage, predicted
before, was 0.25 m from where the simulated flock stood). Predictions only steer the
search: every step is checked against the sheep's worst case (Proposition 2), and the
running system re-verifies with measured positions. Compiled with numba: the planner predicts at
every tree edge.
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
        np.ascontiguousarray(sheep, dtype=float),
        np.ascontiguousarray(c0, dtype=float),
        np.ascontiguousarray(c1, dtype=float),
        float(relaxation),
        float(spacing),
        int(iterations),
    )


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
    # The sheep farthest from the herders settles first, as if alone, and the flock goes
    # with it: under the repulsion rule the one that reaches the middle of the cage keeps
    # it and holds the others off a spacing away, so a flock does not settle centred
    # (docs/results/multi_sheep_prediction.md).
    anchor, far = 0, -1.0
    for i in range(m):
        d = _nearest_distance(c1, out[i, 0], out[i, 1])
        if d > far:
            anchor, far = i, d
    x0, y0 = out[anchor, 0], out[anchor, 1]
    _settle(out, anchor, c1, step, iterations, 0.0)
    dx, dy = out[anchor, 0] - x0, out[anchor, 1] - y0
    for i in range(m):
        if i != anchor:
            out[i, 0] += dx
            out[i, 1] += dy
    for i in range(m):
        if i != anchor:
            _settle(out, i, c1, step, iterations, spacing)
    return out


@njit
def _nearest_distance(c, x, y):
    best = np.inf
    for h in range(c.shape[0]):
        best = min(best, (c[h, 0] - x) ** 2 + (c[h, 1] - y) ** 2)
    return np.sqrt(best)


@njit
def _settle(out, i, c1, step, iterations, spacing):
    """Move sheep i away from its nearest herder in ``iterations`` steps of ``step``, in place."""
    n, m = c1.shape[0], out.shape[0]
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
        blocker = _crowding(out, i, nx, ny, spacing)
        if blocker >= 0:
            # Slide around the sheep in the way, a spacing from it, as a simulated or real
            # sheep keeping its distance does (the part of the move along that circle).
            rx, ry = x0 - out[blocker, 0], y0 - out[blocker, 1]
            r = np.sqrt(rx * rx + ry * ry)
            if r < 1e-9:
                break
            rx, ry = rx / r, ry / r
            along = ux * rx + uy * ry
            tx, ty = ux - along * rx, uy - along * ry
            t = np.sqrt(tx * tx + ty * ty)
            if t < 1e-3:
                break  # straight into it: nowhere to slide
            sx, sy = x0 + step * tx / t, y0 + step * ty / t
            ox, oy = sx - out[blocker, 0], sy - out[blocker, 1]
            o = np.sqrt(ox * ox + oy * oy)
            nx = out[blocker, 0] + max(spacing, r) * ox / o
            ny = out[blocker, 1] + max(spacing, r) * oy / o
            if _crowding(out, i, nx, ny, spacing * (1.0 - 1e-9)) >= 0:
                break
        closer = False
        for h in range(n):
            if (c1[h, 0] - nx) ** 2 + (c1[h, 1] - ny) ** 2 < near * near:
                closer = True  # it would come closer to a herder: the potential would rise
                break
        if closer:
            break
        x0, y0 = nx, ny
    out[i, 0], out[i, 1] = x0, y0


@njit
def _crowding(out, i, x, y, spacing):
    """Return a sheep other than i closer than ``spacing`` to (x, y), or -1."""
    if spacing <= 0:
        return -1
    for j in range(out.shape[0]):
        if j != i and (x - out[j, 0]) ** 2 + (y - out[j, 1]) ** 2 < spacing * spacing:
            return j
    return -1


KERNELS = (_predict, _settle, _nearest_distance, _crowding)


def warm_up() -> None:
    """Compile (or load from numba's cache) this module's kernel."""
    c0 = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    predict_sheep(np.array([[0.3, 0.3]]), c0, c0 + 0.1, 0.1, 0.3)
