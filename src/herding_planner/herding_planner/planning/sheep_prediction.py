"""How the planner predicts where the sheep are after one step (herding + repulsion).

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
re-verifies with measured positions.
"""
from __future__ import annotations

import math

import numpy as np


def predict_sheep(sheep: np.ndarray, c0: np.ndarray, c1: np.ndarray, relaxation: float,
                  spacing: float = 0.0, iterations: int = 6) -> np.ndarray:
    """Predicted sheep positions (m, 2) after the herders move c0 -> c1 and hold still."""
    moved = sheep + (c1.mean(axis=0) - c0.mean(axis=0))
    if relaxation <= 0:
        return moved
    herders = c1.tolist()
    out = moved.tolist()
    step = relaxation / iterations
    for i, y in enumerate(out):
        x0, y0 = y
        for _ in range(iterations):
            d2 = [(hx - x0) ** 2 + (hy - y0) ** 2 for hx, hy in herders]
            order = sorted(range(len(herders)), key=d2.__getitem__)
            near = math.sqrt(d2[order[0]])
            if near == 0.0:
                break
            hx, hy = herders[order[0]]
            ux, uy = (x0 - hx) / near, (y0 - hy) / near
            if len(order) > 1 and math.sqrt(d2[order[1]]) - near < step:
                # Two herders about equally near: away from both.
                gx, gy = herders[order[1]]
                d2nd = math.sqrt(d2[order[1]])
                ux, uy = ux + (x0 - gx) / d2nd, uy + (y0 - gy) / d2nd
                norm = math.hypot(ux, uy)
                if norm < 1e-9:
                    break
                ux, uy = ux / norm, uy / norm
            nx, ny = x0 + step * ux, y0 + step * uy
            if min((hx - nx) ** 2 + (hy - ny) ** 2 for hx, hy in herders) < near * near:
                break          # it would come closer to a herder: the potential would rise
            if spacing > 0 and any(j != i and math.hypot(nx - ox, ny - oy) < spacing
                                   for j, (ox, oy) in enumerate(out)):
                break
            x0, y0 = nx, ny
        out[i] = [x0, y0]
    return np.array(out)
