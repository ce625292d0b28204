"""
The largest one-dimensional persistence of a few points' alpha complex, compiled with numba.

Baseline (b) of the paper's Tables 2-3 (planning/authors_code_baseline.py) calls a
configuration a cage when its alpha complex holds a hole of persistence (death - birth,
in gudhi's squared-radius filtration) of at least a threshold, several times per tree node.
gudhi builds the whole complex for that each time; this kernel gets the same number from
the Delaunay triangulation and the alpha values the cage verification already compiles
(compiled_delaunay.py, compiled_cage.py), by duality in the plane:

* the holes of the complex at radius^2 r are the bounded components of what it does not
  cover yet: the triangles and edges of value above r, joined across those edges (the
  dual graph; the unbounded face is one node, of value infinity);
* lowering r from the top (one descending Kruskal pass over the edges), an edge of value w
  that joins two components is where, with r rising, the younger of them (the one whose
  highest triangle is lower) splits off as a hole: born at w, it dies when its highest
  triangle fills in. Every one-dimensional pair of the complex is one such merge.

Where floating point leaves the triangulation undecided, or herders coincide, the kernel
says so and the caller asks gudhi. Units: squared units of the points.
"""

from __future__ import annotations

from herding_planner.caging.compiled_cage import (
    circumradius2,
    dual_edges_widest_first,
    edge_weights,
)
from herding_planner.caging.compiled_delaunay import triangulate
from herding_planner.jit import njit
import numpy as np

DONE = 0
UNDECIDED = 1  # not finite, coincident points, or a triangulation floating point cannot settle


@njit
def largest_hole_persistence(points):
    """
    Return (status, persistence): the largest death - birth of a hole, 0.0 if there is none.

    ``points`` (n, 2). Status UNDECIDED leaves the case to gudhi.
    """
    n = points.shape[0]
    for i in range(n):
        if not (np.isfinite(points[i, 0]) and np.isfinite(points[i, 1])):
            return UNDECIDED, 0.0
        for j in range(i):
            if points[i, 0] == points[j, 0] and points[i, 1] == points[j, 1]:
                return UNDECIDED, 0.0
    if n < 3:
        return DONE, 0.0
    px = np.ascontiguousarray(points[:, 0])
    py = np.ascontiguousarray(points[:, 1])
    tri = np.empty((2 * n - 5 if n > 3 else 1, 3), np.int64)
    owner = np.empty(n * n, np.int64)
    count = triangulate(px, py, tri, owner)
    if count < 0:
        return UNDECIDED, 0.0
    if count == 0:
        return DONE, 0.0  # collinear: no triangle, no hole
    weight = np.full(n * n, np.inf)
    edge_weights(px, py, tri, owner, count, n, weight)
    top = np.empty(count + 1)  # per component label: its highest triangle's value
    for t in range(count):
        top[t] = circumradius2(px, py, tri[t, 0], tri[t, 1], tri[t, 2])
    top[count] = np.inf  # the unbounded face
    ew, left, right = dual_edges_widest_first(tri, owner, weight, count, n)
    comp = np.arange(count + 1)
    best = 0.0
    for j in range(len(ew)):
        r1, r2 = comp[left[j]], comp[right[j]]
        if r1 == r2:
            continue
        young, old = (r1, r2) if top[r1] < top[r2] else (r2, r1)
        best = max(best, top[young] - ew[j])
        for t in range(count + 1):
            if comp[t] == young:
                comp[t] = old
    return DONE, best


KERNELS = (largest_hole_persistence,)


def warm_up() -> None:
    """Compile (or load from numba's cache) this module's kernel."""
    largest_hole_persistence(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]))
