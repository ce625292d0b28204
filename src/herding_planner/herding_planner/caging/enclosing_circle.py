"""
The smallest circle enclosing a set of points (Welzl's algorithm, exact up to rounding).

Used by cage acquisition (paper section 6): the circle that is guaranteed to hold
every sheep at time 0.
"""

from __future__ import annotations

import math
import random

from herding_planner.caging.points import as_points
import numpy as np
from numpy.typing import ArrayLike

# Relative slack for "inside the circle" under rounding.
_EPS = 1e-12


def _circle_two(a, b):
    cx, cy = (a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0
    return cx, cy, math.dist(a, b) / 2.0


def _circle_three(a, b, c):
    ax, ay = a
    bx, by = b[0] - ax, b[1] - ay
    cx, cy = c[0] - ax, c[1] - ay
    det = 2.0 * (bx * cy - by * cx)
    if det == 0.0:  # collinear: the two farthest apart span the circle
        pairs = [(a, b), (a, c), (b, c)]
        return _circle_two(*max(pairs, key=lambda p: math.dist(*p)))
    b2, c2 = bx * bx + by * by, cx * cx + cy * cy
    ux = (cy * b2 - by * c2) / det
    uy = (bx * c2 - cx * b2) / det
    return ax + ux, ay + uy, math.hypot(ux, uy)


def _inside(circle, p) -> bool:
    cx, cy, r = circle
    return math.hypot(p[0] - cx, p[1] - cy) <= r * (1.0 + _EPS) + _EPS


def smallest_enclosing_circle(points: ArrayLike, seed: int = 0) -> tuple[np.ndarray, float]:
    """
    (centre (2,), radius) of the smallest circle holding every point [m].

    Welzl's randomised incremental algorithm, expected linear time; ``seed`` fixes the
    shuffle so results are reproducible. A single point gives radius 0.
    """
    pts = as_points(points, 'points')
    if len(pts) == 0:
        raise ValueError('points: the enclosing circle of no points is undefined')
    order = [tuple(p) for p in pts.tolist()]
    random.Random(seed).shuffle(order)
    circle = (order[0][0], order[0][1], 0.0)
    for i, p in enumerate(order):
        if _inside(circle, p):
            continue
        circle = (p[0], p[1], 0.0)
        for j in range(i):
            q = order[j]
            if _inside(circle, q):
                continue
            circle = _circle_two(p, q)
            for k in range(j):
                r = order[k]
                if not _inside(circle, r):
                    circle = _circle_three(p, q, r)
    return np.array(circle[:2]), float(circle[2])
