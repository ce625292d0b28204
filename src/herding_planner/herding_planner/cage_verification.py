"""Cage verification (paper section 7, Algorithm 3, Proposition 1).

Herders at x_1..x_n induce the potential p_d(d_c(x)); its superlevel set at level
p_d(R) is the union of discs of radius R about the herders, whose topology the alpha
complex A(R) carries (gudhi; its filtration values are squared radii). In the plane
the first homology classes of A(R) are its bounded holes: groups of Delaunay
triangles not yet in A(R), joined across edges not yet in A(R), that do not reach the
unbounded face. A sheep at y is caged when some hole of some A(R) with R < d_c(y)
holds it; the boundary of that hole is its caging chain g, a closed polygon of
herders, and every point of g is within omega(g) (half its longest segment) of a
herder, so the chain is a fence of potential p_d(omega(g)) > p_d(d_c(y)).

The *optimal* chain (Proposition 1) is the one of the smallest R. With dual-graph
edge weights equal to the filtration values of the Delaunay edges, the hole holding
y's triangle closes at R^2 = the bottleneck (widest-path) value from that triangle
to the unbounded face, so one maximum-spanning-forest pass (Kruskal, descending)
gives the optimal R for every triangle at once.

Units: metres in, metres out; chain indices refer to the rows of ``herders``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import gudhi
import numpy as np

from .points import as_points
from .potential import DEFAULT_POTENTIAL, DistancePotential

_OUTSIDE = -1  # the unbounded face in the dual graph


class SheepCage(NamedTuple):
    """Verification result for one sheep.

    ``chain`` is the optimal caging chain (herder indices, counter-clockwise, starting
    at the smallest index). It is also given for a sheep that sits in a hole but too
    close to a herder to be caged (``caged`` False, margin <= 0), since that chain is
    the fence the sheep would break.
    """

    caged: bool
    chain: tuple[int, ...]
    chain_width: float        # omega(g) [m]; nan without a chain
    distance: float           # d(y): distance to the nearest herder [m]
    margin: float             # d(y) - omega(g) [m]; nan without a chain
    fence_potential: float    # p_d(omega(g)); nan without a chain
    potential: float          # p_d(d(y))
    reason: str = ""          # why not caged; empty when caged
    # The chain's longest segment as two herder indices: the fence is weakest at its
    # midpoint (where an escaping sheep heads). None without a chain.
    weakest_segment: tuple[int, int] | None = None


@dataclass(frozen=True)
class CageReport:
    """Verification of a whole flock: the flock is caged only if every sheep is."""

    sheep: tuple[SheepCage, ...]
    p_max: float              # the paper's P_max: max over sheep of p_d(d(y))

    @property
    def all_caged(self) -> bool:
        return bool(self.sheep) and all(s.caged for s in self.sheep)

    @property
    def min_margin(self) -> float:
        """Smallest margin over all sheep [m]; -inf if any sheep has no chain at all."""
        margins = [s.margin if s.chain else -math.inf for s in self.sheep]
        return min(margins) if margins else math.nan


class HoleComplex:
    """The alpha filtration of a herder configuration, digested for hole look-ups.

    Built once per configuration and reused for every sheep.
    """

    def __init__(self, herders: np.ndarray):
        # Plain Python containers: for a handful of herders numpy's per-call overhead
        # would dominate. gudhi lists every simplex's vertices in increasing order.
        self.points = herders.tolist()
        edge_weight: dict[tuple[int, int], float] = {}
        sorted_triangles: list[list[int]] = []
        # Keep the tree referenced: gudhi's skeleton iterator does not, and reads freed memory.
        simplex_tree = gudhi.AlphaComplex(points=herders).create_simplex_tree()
        for simplex, value in simplex_tree.get_skeleton(2):
            if len(simplex) == 2:
                edge_weight[(simplex[0], simplex[1])] = value
            elif len(simplex) == 3:
                sorted_triangles.append(simplex)
        self.edge_weight = edge_weight
        self.triangles: list[tuple[int, int, int]] = []
        # Dual graph: each Delaunay edge joins its two triangles, or its one triangle
        # and the unbounded face.
        sides: dict[tuple[int, int], list[int]] = {}
        for t, (a, b, c) in enumerate(sorted_triangles):
            sides.setdefault((a, b), []).append(t)
            sides.setdefault((b, c), []).append(t)
            sides.setdefault((a, c), []).append(t)
        self.across = {edge: (ts[0], ts[1] if len(ts) == 2 else _OUTSIDE) for edge, ts in sides.items()}
        points = self.points
        for a, b, c in sorted_triangles:
            (ax, ay), (bx, by), (cx, cy) = points[a], points[b], points[c]
            ccw = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax) > 0
            self.triangles.append((a, b, c) if ccw else (a, c, b))
        self.birth = self._hole_birth()

    def _hole_birth(self) -> list[float]:
        """Per triangle: the squared radius at which its hole is sealed off from outside."""
        parent = list(range(len(self.triangles) + 1))   # last slot is the unbounded face
        outside = len(self.triangles)
        members = [[t] for t in range(len(self.triangles))] + [[]]
        birth = [math.inf] * len(self.triangles)

        def find(i: int) -> int:
            while parent[i] != i:
                parent[i] = parent[parent[i]]
                i = parent[i]
            return i

        for edge in sorted(self.across, key=self.edge_weight.__getitem__, reverse=True):
            t1, t2 = self.across[edge]
            if t1 == _OUTSIDE:
                continue
            r1, r2 = find(t1), find(outside if t2 == _OUTSIDE else t2)
            if r1 == r2:
                continue
            root_out = find(outside)
            if root_out in (r1, r2):
                sealed = r2 if r1 == root_out else r1
                for t in members[sealed]:
                    birth[t] = self.edge_weight[edge]
            parent[r1] = r2
            members[r2].extend(members[r1])
            members[r1] = []
        return birth

    def locate(self, y) -> int:
        """Index of a Delaunay triangle holding point y (its boundary included), or -1."""
        x0, y0 = y
        points = self.points
        for t, (a, b, c) in enumerate(self.triangles):
            (ax, ay), (bx, by), (cx, cy) = points[a], points[b], points[c]
            if ((bx - ax) * (y0 - ay) - (by - ay) * (x0 - ax) >= 0
                    and (cx - bx) * (y0 - by) - (cy - by) * (x0 - bx) >= 0
                    and (ax - cx) * (y0 - cy) - (ay - cy) * (x0 - cx) >= 0):
                return t
        return -1

    def hole_boundary(self, triangle: int) -> list[list[int]]:
        """Boundary cycles (counter-clockwise around the hole) of ``triangle``'s hole at its birth."""
        level = self.birth[triangle]
        hole = {triangle}
        stack = [triangle]
        while stack:
            a, b, c = self.triangles[stack.pop()]
            for u, v in ((a, b), (b, c), (c, a)):
                edge = (u, v) if u < v else (v, u)
                if self.edge_weight[edge] > level:
                    t1, t2 = self.across[edge]
                    for t in (t1, t2):
                        if t != _OUTSIDE and t not in hole:
                            hole.add(t)
                            stack.append(t)
        outgoing: dict[int, list[int]] = {}
        for t in hole:
            a, b, c = self.triangles[t]
            for u, v in ((a, b), (b, c), (c, a)):
                if self.edge_weight[(u, v) if u < v else (v, u)] <= level:
                    outgoing.setdefault(u, []).append(v)
        return self._trace(outgoing)

    def _trace(self, outgoing: dict[int, list[int]]) -> list[list[int]]:
        # Walk the directed boundary edges (hole on the left). Where the hole pinches
        # at a vertex, take the first edge clockwise from the way back, which keeps
        # each walk on one lobe, so every cycle is a simple polygon.
        cycles = []
        points = self.points
        while outgoing:
            start = min(outgoing)
            previous, current = None, start
            cycle = []
            while True:
                cycle.append(current)
                choices = outgoing[current]
                if len(choices) == 1 or previous is None:
                    nxt = choices[0]
                else:
                    cx, cy = points[current]
                    back = math.atan2(points[previous][1] - cy, points[previous][0] - cx)
                    nxt = min(choices, key=lambda w: (back - math.atan2(points[w][1] - cy, points[w][0] - cx))
                              % (2 * math.pi) or 2 * math.pi)
                choices.remove(nxt)
                if not choices:
                    del outgoing[current]
                previous, current = current, nxt
                if current == start:
                    break
            cycles.append(cycle)
        return cycles


def _inside_polygon(y, polygon) -> bool:
    """Ray casting; a point on an edge may fall either way (the caller checks edges)."""
    x0, y0 = y
    inside = False
    xj, yj = polygon[-1]
    for xi, yi in polygon:
        if (yi > y0) != (yj > y0) and x0 < xj + (y0 - yj) * (xi - xj) / (yi - yj):
            inside = not inside
        xj, yj = xi, yi
    return inside


def _distance_to_polygon_edges(y, polygon) -> float:
    x0, y0 = y
    best = math.inf
    xj, yj = polygon[-1]
    for xi, yi in polygon:
        dx, dy = xi - xj, yi - yj
        length2 = dx * dx + dy * dy
        t = 0.0 if length2 == 0 else min(1.0, max(0.0, ((x0 - xj) * dx + (y0 - yj) * dy) / length2))
        best = min(best, math.hypot(xj + t * dx - x0, yj + t * dy - y0))
        xj, yj = xi, yi
    return best


def _canonical(cycle: list[int]) -> tuple[int, ...]:
    k = cycle.index(min(cycle))
    return tuple(cycle[k:] + cycle[:k])


def verify_cage(herders, sheep, potential: DistancePotential = DEFAULT_POTENTIAL) -> CageReport:
    """Which sheep the herders cage, and by which optimal chain (Algorithm 3).

    ``herders``: (n, 2) positions [m]; ``sheep``: (m, 2) positions [m]. Coincident
    herders count once (they induce the same potential); ``chain`` then names the
    first of them. Raises ValueError for NaN/inf or wrongly shaped input.
    """
    herders = as_points(herders, "herders")
    sheep = as_points(sheep, "sheep")
    if len(herders) == 0:
        return _report([_uncaged(math.inf, "there are no herders") for _ in sheep], potential)
    herder_list = herders.tolist()
    distances = [min(math.dist(y, x) for x in herder_list) for y in sheep.tolist()]

    unique_index = _distinct(herder_list)
    if len(unique_index) < 3:
        why = (f"fewer than 3 herders ({len(herders)})" if len(herders) < 3
               else f"fewer than 3 distinct herder positions ({len(unique_index)}; the rest coincide)")
        return _report([_uncaged(d, why) for d in distances], potential)
    complex_ = HoleComplex(herders[unique_index])
    if not complex_.triangles:
        why = "the herders are collinear, so they enclose no region"
        return _report([_uncaged(d, why) for d in distances], potential)

    results = []
    chains_by_triangle: dict[int, list[list[int]]] = {}
    for y, d in zip(sheep.tolist(), distances):
        t = complex_.locate(y) if d > 0.0 else -1
        if d == 0.0:
            results.append(_uncaged(d, "the sheep is on a herder"))
        elif t < 0:
            results.append(_uncaged(d, "the sheep is outside the herders' convex hull, "
                                       "so no chain of herders surrounds it"))
        else:
            if t not in chains_by_triangle:
                chains_by_triangle[t] = complex_.hole_boundary(t)
            results.append(_judge(y, d, chains_by_triangle[t], complex_.points, unique_index))
    return _report(results, potential)


def _judge(y, d, cycles, points, unique_index) -> dict:
    for cycle in cycles:
        polygon = [points[i] for i in cycle]
        edge_distance = _distance_to_polygon_edges(y, polygon)
        if edge_distance == 0.0 or _inside_polygon(y, polygon):
            break
    else:  # numerically on the hole's rim
        return _uncaged(d, "the sheep is on the boundary of a hole of the herders' complex")
    lengths = [math.dist(polygon[i - 1], polygon[i]) for i in range(len(polygon))]
    longest = max(range(len(lengths)), key=lengths.__getitem__)   # segment (longest-1, longest)
    width = lengths[longest] / 2.0
    chain = [unique_index[i] for i in cycle]
    result = dict(caged=False, chain=_canonical(chain), chain_width=width, distance=d,
                  margin=d - width, weakest_segment=(chain[longest - 1], chain[longest]), reason="")
    if edge_distance <= 1e-12 * max(1.0, width):
        result["reason"] = "the sheep is on a segment of its caging chain"
    elif d <= width:
        result["reason"] = (
            f"the sheep is as close to a herder (d = {d:.3g} m) as the chain's weakest point "
            f"(width {width:.3g} m) or closer, so its potential is not below the fence's")
    else:
        result["caged"] = True
    return result


def _report(results: list[dict], potential: DistancePotential) -> CageReport:
    """SheepCage records with their potentials, evaluated in one vectorised call."""
    values = np.asarray(potential(np.array([r["distance"] for r in results]
                                           + [r["chain_width"] for r in results], dtype=float)),
                        dtype=float).tolist()
    m = len(results)
    sheep = tuple(SheepCage(potential=values[i], fence_potential=values[m + i], **r)
                  for i, r in enumerate(results))
    return CageReport(sheep, max(values[:m]) if m else math.nan)


def _uncaged(d: float, reason: str) -> dict:
    return dict(caged=False, chain=(), chain_width=math.nan, distance=float(d), margin=math.nan,
                weakest_segment=None, reason=reason)


def _distinct(points: list) -> list[int]:
    """Indices of the first herder at each distinct position."""
    rows = list(map(tuple, points))
    if len(set(rows)) == len(rows):
        return list(range(len(rows)))
    first: dict[tuple, int] = {}
    return [first.setdefault(row, i) for i, row in enumerate(rows) if row not in first]


def is_caging(herders, sheep, potential: DistancePotential = DEFAULT_POTENTIAL) -> bool:
    """True if the herders cage every sheep."""
    return verify_cage(herders, sheep, potential).all_caged
