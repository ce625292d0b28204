"""
Cage verification through gudhi's alpha complex: the reference path of Algorithm 3.

Herders at x_1..x_n induce the potential p_d(d_c(x)); its superlevel set at level
p_d(R) is the union of discs of radius R about the herders, whose topology the alpha
complex A(R) carries (gudhi; its filtration values are squared radii). In the plane
the first homology classes of A(R) are its bounded holes: groups of Delaunay
triangles not yet in A(R), joined across edges not yet in A(R), that do not reach the
unbounded face. The *optimal* chain (Proposition 1) is the boundary of the hole of the
smallest R holding the sheep. With dual-graph edge weights equal to the filtration
values of the Delaunay edges, the hole holding y's triangle closes at R^2 = the
bottleneck (widest-path) value from that triangle to the unbounded face, so one
maximum-spanning-forest pass (Kruskal, descending) gives the optimal R for every
triangle at once.

Any number of herders; the compiled path (compiled_cage.py) computes the same for
small teams. The independent judges (mission_check, path_verification) use this one.
"""

from __future__ import annotations

import math

import gudhi
from herding_planner.caging.cage_reasons import (
    ON_HERDER_TEXT,
    ON_HOLE_BOUNDARY_TEXT,
    ON_SEGMENT_TEXT,
    OUTSIDE_HULL_TEXT,
    too_close_text,
    uncaged,
)
import numpy as np

_OUTSIDE = -1  # the unbounded face in the dual graph
_ON_EDGE = 1e-12  # relative distance below which a sheep counts as on a chain segment


def _length(a, b) -> float:
    # The compiled path's formula, so both paths agree to the last bit.
    dx, dy = b[0] - a[0], b[1] - a[1]
    return math.sqrt(dx * dx + dy * dy)


def hole_results(
    herders: np.ndarray, sheep: list, distances: list, unique_index: list[int]
) -> list[tuple] | None:
    """
    Algorithm 3's rows (see cage_reasons) for distinct, not collinear ``herders``.

    Returns None when the herders span no triangle (collinear).
    """
    complex_ = HoleComplex(herders)
    if not complex_.triangles:
        return None
    results = []
    holes: dict[int, list[_Chain]] = {}  # boundary cycles, shared by every triangle of a hole
    located = complex_.locate_all(np.asarray(sheep, dtype=float)).tolist()
    for y, d, t in zip(sheep, distances, located):
        if d == 0.0:
            results.append(uncaged(d, ON_HERDER_TEXT))
        elif t < 0:
            results.append(uncaged(d, OUTSIDE_HULL_TEXT))
        else:
            if t not in holes:
                hole, cycles = complex_.hole_boundary(t)
                holes.update(
                    dict.fromkeys(hole, [_Chain(c, complex_.points, unique_index) for c in cycles])
                )
            results.append(judge(y, d, holes[t]))
    return results


class HoleComplex:
    """
    The alpha filtration of a herder configuration, digested for hole look-ups.

    Built once per configuration and reused for every sheep.
    """

    def __init__(self, herders: np.ndarray):
        # Plain Python containers: for a handful of herders numpy's per-call overhead
        # would dominate. gudhi lists every simplex's vertices in increasing order.
        self.points = points = herders.tolist()
        edge_weight: dict[tuple[int, int], float] = {}
        triangles: list[tuple[int, int, int]] = []
        sides: dict[tuple[int, int], list[int]] = {}
        # Keep the tree referenced: gudhi's skeleton iterator does not, and reads freed memory.
        simplex_tree = gudhi.AlphaComplex(points=herders).create_simplex_tree()
        for simplex, value in simplex_tree.get_skeleton(2):
            if len(simplex) == 2:
                edge_weight[(simplex[0], simplex[1])] = value
            elif len(simplex) == 3:
                a, b, c = simplex
                t = len(triangles)
                # Dual graph: each Delaunay edge joins its two triangles, or its one
                # triangle and the unbounded face.
                for edge in ((a, b), (b, c), (a, c)):
                    if edge in sides:
                        sides[edge].append(t)
                    else:
                        sides[edge] = [t]
                (ax, ay), (bx, by), (cx, cy) = points[a], points[b], points[c]
                ccw = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax) > 0
                triangles.append((a, b, c) if ccw else (a, c, b))
        self.edge_weight = edge_weight
        self.triangles = triangles
        self.across = {
            edge: (ts[0], ts[1] if len(ts) == 2 else _OUTSIDE) for edge, ts in sides.items()
        }
        self.birth = self._hole_birth()

    def _hole_birth(self) -> list[float]:
        """Per triangle: the squared radius at which its hole is sealed off from outside."""
        count = len(self.triangles)
        outside = count  # the unbounded face's slot
        parent = list(range(count + 1))
        members = [[t] for t in range(count)] + [[]]
        birth = [math.inf] * count
        weight = self.edge_weight

        def find(i: int) -> int:
            while parent[i] != i:
                parent[i] = parent[parent[i]]
                i = parent[i]
            return i

        for edge in sorted(self.across, key=weight.__getitem__, reverse=True):
            t1, t2 = self.across[edge]
            r1, r2 = find(t1), find(outside if t2 == _OUTSIDE else t2)
            if r1 == r2:
                continue
            root_out = find(outside)
            if root_out == r1 or root_out == r2:
                # This edge is the widest way out for every triangle of the other side.
                sealed = r2 if r1 == root_out else r1
                value = weight[edge]
                for t in members[sealed]:
                    birth[t] = value
            parent[r1] = r2
            members[r2] += members[r1]
            members[r1] = []
        return birth

    def locate_all(self, ys: np.ndarray) -> np.ndarray:
        """
        Per row of ys (m, 2).

        The index of the first Delaunay triangle holding it (its boundary included), else
        of the nearest miss scaled by the triangle's size (rounding can put a point on a
        shared edge outside both triangles) if within 1e-12, else -1.
        """
        corners = np.asarray(self.points)[np.asarray(self.triangles)]  # (T, 3, 2)
        (ax, ay), (bx, by), (cx, cy) = (corners[:, k].T for k in range(3))
        x0, y0 = ys[:, :1], ys[:, 1:]
        s1 = (bx - ax) * (y0 - ay) - (by - ay) * (x0 - ax)  # (m, T)
        s2 = (cx - bx) * (y0 - by) - (cy - by) * (x0 - bx)
        s3 = (ax - cx) * (y0 - cy) - (ay - cy) * (x0 - cx)
        inside = (s1 >= 0) & (s2 >= 0) & (s3 >= 0)
        worst = np.minimum(np.minimum(s1, s2), s3) / (
            (bx - ax) ** 2 + (by - ay) ** 2 + (cx - ax) ** 2 + (cy - ay) ** 2
        )
        near_miss = np.where(worst.max(axis=1) > -1e-12, worst.argmax(axis=1), -1)
        return np.where(inside.any(axis=1), inside.argmax(axis=1), near_miss)

    def hole_boundary(self, triangle: int) -> tuple[set[int], list[list[int]]]:
        """
        ``triangle``'s hole at its birth: its triangles and its boundary cycles.

        The cycles run counter-clockwise around the hole. Every triangle of the hole
        has the same birth (its way out crosses the same rim), so they share the result.
        """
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
        return hole, self._trace(outgoing)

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
                    nxt = min(
                        choices,
                        key=lambda w: (
                            (back - math.atan2(points[w][1] - cy, points[w][0] - cx))
                            % (2 * math.pi)
                            or 2 * math.pi
                        ),
                    )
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
        t = (
            0.0
            if length2 == 0
            else min(1.0, max(0.0, ((x0 - xj) * dx + (y0 - yj) * dy) / length2))
        )
        ex, ey = xj + t * dx - x0, yj + t * dy - y0
        best = min(best, math.sqrt(ex * ex + ey * ey))
        xj, yj = xi, yi
    return best


def _canonical(cycle: list[int]) -> tuple[int, ...]:
    k = cycle.index(min(cycle))
    return tuple(cycle[k:] + cycle[:k])


class _Chain:
    """One boundary cycle of a hole, measured once for every sheep in that hole."""

    __slots__ = ('polygon', 'width', 'chain', 'weakest')

    def __init__(self, cycle: list[int], points: list, unique_index: list[int]):
        self.polygon = [points[i] for i in cycle]
        lengths = [_length(self.polygon[i - 1], self.polygon[i]) for i in range(len(cycle))]
        longest = max(range(len(lengths)), key=lengths.__getitem__)  # segment (longest-1, longest)
        self.width = lengths[longest] / 2.0
        chain = [unique_index[i] for i in cycle]
        self.chain = _canonical(chain)
        self.weakest = (chain[longest - 1], chain[longest])


def judge(y, d, chains: list[_Chain]) -> tuple:
    for g in chains:
        if _inside_polygon(y, g.polygon):
            break
    else:
        # Ray casting may put a point on an edge on either side; such a point is on a
        # chain, where no cage can hold it.
        for g in chains:
            if _distance_to_polygon_edges(y, g.polygon) <= _ON_EDGE * (1.0 + d):
                break
        else:
            return uncaged(d, ON_HOLE_BOUNDARY_TEXT)
    width = g.width
    reason = ''
    # A sheep on a chain segment is within half that segment of a herder, so margin <= 0:
    # only then is the (costlier) on-segment test needed, for the reason.
    if d <= width:
        if _distance_to_polygon_edges(y, g.polygon) <= _ON_EDGE * (1.0 + width):
            reason = ON_SEGMENT_TEXT
        else:
            reason = too_close_text(d, width)
    return (d > width, g.chain, width, d, d - width, reason, g.weakest)
