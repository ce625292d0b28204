"""
How the planner predicts where the sheep are after one step (herding + repulsion).

The paper leaves the prediction open (its authors' code ignored the sheep). Ours:

1. herding phase: every sheep moves with the cage, by the displacement of the
   herders' centroid;
2. repulsion phase: every sheep then moves directly away from its nearest herder,
   never decreasing its distance to the nearest herder (the paper's assumption for
   this phase), for at most ``relaxation`` metres in total, and stops where it would
   come closer than ``spacing`` to another sheep. Where two herders are about equally
   near it moves away from both (along their bisector).

Step 2 is what makes a flock settle in the middle of its cage, which is what lets the
planner reshape the cage around it. Predictions only steer the search: every step is
checked against the sheep's worst case (Proposition 2), and the running system
re-verifies with measured positions. Compiled with numba: the planner predicts at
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


KERNELS = (_predict,)


def warm_up() -> None:
    """Compile (or load from numba's cache) this module's kernel."""
    c0 = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    predict_sheep(np.array([[0.3, 0.3]]), c0, c0 + 0.1, 0.1, 0.3)
