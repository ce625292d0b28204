"""
Cage verification for small teams, compiled with numba (the fast path of Algorithm 3).

The same computation as the gudhi path in ``gudhi_holes.py``, for up to
``MAX_HERDERS`` distinct herders and ``MAX_SHEEP`` sheep:

1. the Delaunay triangulation of the herders (compiled_delaunay.py; cocircular points,
   where the triangulation is not unique, may end with either diagonal: the alpha values
   and so every hole and chain width are the same either way);
2. the alpha filtration of its edges: (l / 2)^2 for a Gabriel edge, else the smallest
   squared circumradius of its triangles (what gudhi's propagation gives in the plane);
3. hole births by one descending Kruskal pass over the dual graph, the hole of each
   sheep's triangle, its boundary cycles, and the chain that holds the sheep.

Where floating point leaves the triangulation undecided (an orientation within its rounding error,
a flip that would not terminate) the kernel reports ``FAILED`` and the caller uses the gudhi path,
whose predicates are exact. Distances are ``sqrt(dx*dx + dy*dy)`` in both paths, so verdicts agree
even where a sheep sits exactly at a chain's width. Units: metres.
"""

from __future__ import annotations

from herding_planner.caging.compiled_delaunay import orient, third, triangulate
from herding_planner.jit import njit
import numpy as np

MAX_HERDERS = 16
MAX_SHEEP = 10

# Per-sheep outcome codes (the reasons of cage_verification's SheepCage).
CAGED = 0
ON_HERDER = 1
OUTSIDE_HULL = 2
ON_HOLE_BOUNDARY = 3
ON_SEGMENT = 4
TOO_CLOSE = 5
# Whole-call outcomes besides CAGED (done).
COLLINEAR = 6
FAILED = 7
NOT_FINITE = 8
TOO_FEW = 9

_ON_EDGE = 1e-12  # as the gudhi path: relative distance counted as on a segment


@njit
def edge_weights(px, py, tri, owner, count, k, weight):
    """Alpha filtration value (squared radius) of every Delaunay edge, in weight[a * k + b]."""
    for t in range(count):
        for e in range(3):
            a, b = tri[t, e], tri[t, (e + 1) % 3]
            if a > b and owner[b * k + a] >= 0:
                continue  # done from the other side
            dx, dy = px[b] - px[a], py[b] - py[a]
            value = 0.25 * (dx * dx + dy * dy)
            attached = False
            smallest = np.inf
            for side in range(2):
                s = t if side == 0 else owner[b * k + a]
                if s < 0:
                    continue
                c = third(tri, s, a, b)
                if (px[a] - px[c]) * (px[b] - px[c]) + (py[a] - py[c]) * (py[b] - py[c]) < 0.0:
                    attached = True
                r2 = circumradius2(px, py, tri[s, 0], tri[s, 1], tri[s, 2])
                if r2 < smallest:
                    smallest = r2
            if attached:
                value = smallest
            weight[a * k + b] = value
            weight[b * k + a] = value


@njit
def circumradius2(px, py, a, b, c):
    """Squared circumradius of the triangle a, b, c: its alpha filtration value."""
    ab = (px[b] - px[a]) ** 2 + (py[b] - py[a]) ** 2
    bc = (px[c] - px[b]) ** 2 + (py[c] - py[b]) ** 2
    ca = (px[a] - px[c]) ** 2 + (py[a] - py[c]) ** 2
    area2 = orient(px, py, a, b, c)
    return ab * bc * ca / (4.0 * area2 * area2)


@njit
def dual_edges_widest_first(tri, owner, weight, count, k):
    """
    (weights, left, right): every Delaunay edge once, widest (highest alpha value) first.

    ``left`` and ``right`` are the triangles on its two sides, ``count`` for the unbounded
    face: the edges of the dual graph. Equal weights keep the triangles' order (stable).
    """
    ew = np.empty(3 * count)
    left = np.empty(3 * count, np.int64)
    right = np.empty(3 * count, np.int64)
    n_edges = 0
    for t in range(count):
        for e in range(3):
            a, b = tri[t, e], tri[t, (e + 1) % 3]
            if a > b and owner[b * k + a] >= 0:
                continue  # an inner edge, taken from its other triangle
            side, other = owner[a * k + b], owner[b * k + a]
            ew[n_edges] = weight[a * k + b]
            left[n_edges] = side if side >= 0 else count
            right[n_edges] = other if other >= 0 else count
            n_edges += 1
    order = np.argsort(-ew[:n_edges], kind='mergesort')
    return ew[order], left[order], right[order]


@njit
def _hole_births(tri, owner, weight, count, k, birth):
    """Per triangle: the squared radius at which its hole is sealed off from outside."""
    ew, left, right = dual_edges_widest_first(tri, owner, weight, count, k)
    comp = np.arange(count + 1)  # comp[count]: the unbounded face
    birth[:count] = np.inf
    for j in range(len(ew)):
        r1, r2 = comp[left[j]], comp[right[j]]
        if r1 == r2:
            continue
        out = comp[count]
        if r1 == out or r2 == out:
            sealed = r2 if r1 == out else r1
            for t in range(count):
                if comp[t] == sealed:
                    birth[t] = ew[j]
        for t in range(count + 1):
            if comp[t] == r1:
                comp[t] = r2


@njit
def _locate(px, py, tri, count, x0, y0):
    best, best_t = -np.inf, -1
    for t in range(count):
        a, b, c = tri[t, 0], tri[t, 1], tri[t, 2]
        ax, ay, bx, by, cx, cy = px[a], py[a], px[b], py[b], px[c], py[c]
        s1 = (bx - ax) * (y0 - ay) - (by - ay) * (x0 - ax)
        s2 = (cx - bx) * (y0 - by) - (cy - by) * (x0 - bx)
        s3 = (ax - cx) * (y0 - cy) - (ay - cy) * (x0 - cx)
        if s1 >= 0 and s2 >= 0 and s3 >= 0:
            return t
        worst = min(s1, s2, s3) / (
            (bx - ax) ** 2 + (by - ay) ** 2 + (cx - ax) ** 2 + (cy - ay) ** 2
        )
        if worst > best:
            best, best_t = worst, t
    return best_t if best > -1e-12 else -1


@njit
def _hole_cycles(px, py, tri, owner, weight, birth, count, k, start_t, cycles, cycle_len):
    """
    Trace the boundary cycles of start_t's hole at its birth; return how many.

    Counter-clockwise, each starting at its smallest vertex, in the order the gudhi path
    traces them.
    """
    level = birth[start_t]
    in_hole = np.zeros(count, np.bool_)
    stack = np.empty(count, np.int64)
    in_hole[start_t] = True
    stack[0] = start_t
    top = 1
    while top > 0:
        top -= 1
        t = stack[top]
        for e in range(3):
            a, b = tri[t, e], tri[t, (e + 1) % 3]
            if weight[a * k + b] > level:
                for s in (owner[a * k + b], owner[b * k + a]):
                    if s >= 0 and not in_hole[s]:
                        in_hole[s] = True
                        stack[top] = s
                        top += 1
    out_to = np.empty((k, k), np.int64)
    out_n = np.zeros(k, np.int64)
    for t in range(count):
        if in_hole[t]:
            for e in range(3):
                a, b = tri[t, e], tri[t, (e + 1) % 3]
                if weight[a * k + b] <= level:
                    out_to[a, out_n[a]] = b
                    out_n[a] += 1
    n_cycles = 0
    while True:
        start = -1
        for v in range(k):
            if out_n[v] > 0:
                start = v
                break
        if start < 0:
            return n_cycles
        previous, current = -1, start
        length = 0
        while True:
            cycles[n_cycles, length] = current
            length += 1
            choices = out_n[current]
            pick = 0
            if choices > 1 and previous >= 0:
                cx, cy = px[current], py[current]
                back = np.arctan2(py[previous] - cy, px[previous] - cx)
                best = np.inf
                for i in range(choices):
                    w = out_to[current, i]
                    turn = (back - np.arctan2(py[w] - cy, px[w] - cx)) % (2 * np.pi)
                    if turn == 0.0:
                        turn = 2 * np.pi
                    if turn < best:
                        best, pick = turn, i
            nxt = out_to[current, pick]
            out_to[current, pick] = out_to[current, choices - 1]
            out_n[current] -= 1
            previous, current = current, nxt
            if current == start or length >= k:
                break
        cycle_len[n_cycles] = length
        n_cycles += 1


@njit
def _inside(px, py, cycle, length, x0, y0):
    inside = False
    j = cycle[length - 1]
    for idx in range(length):
        i = cycle[idx]
        if (py[i] > y0) != (py[j] > y0) and x0 < px[j] + (y0 - py[j]) * (px[i] - px[j]) / (
            py[i] - py[j]
        ):
            inside = not inside
        j = i
    return inside


@njit
def _edge_distance(px, py, cycle, length, x0, y0):
    best = np.inf
    j = cycle[length - 1]
    for idx in range(length):
        i = cycle[idx]
        dx, dy = px[i] - px[j], py[i] - py[j]
        length2 = dx * dx + dy * dy
        s = (
            0.0
            if length2 == 0
            else min(1.0, max(0.0, ((x0 - px[j]) * dx + (y0 - py[j]) * dy) / length2))
        )
        ex, ey = px[j] + s * dx - x0, py[j] + s * dy - y0
        best = min(best, np.sqrt(ex * ex + ey * ey))
        j = i
    return best


# Columns of the kernel's per-sheep output rows; the chain follows from CHAIN on.
CODE, CHAIN_LEN, WIDTH, DISTANCE, WEAK_A, WEAK_B, CHAIN = range(7)


@njit
def verify_packed(herders, sheep):
    """
    Algorithm 3 for herders (n, 2) and sheep (m, 2): (status, rows).

    status CAGED: ``rows`` (m, CHAIN + n) holds per sheep its outcome code, chain
    length, width, distance, weakest segment and chain (herder rows; coincident herders
    count once, by their first row). Any other status (NOT_FINITE, TOO_FEW distinct
    positions, COLLINEAR, FAILED) leaves the case to the gudhi path, which explains it.
    """
    n, m = herders.shape[0], sheep.shape[0]
    rows = np.full((m, CHAIN + n), np.nan)
    for i in range(n):
        if not (np.isfinite(herders[i, 0]) and np.isfinite(herders[i, 1])):
            return NOT_FINITE, rows
    for s in range(m):
        if not (np.isfinite(sheep[s, 0]) and np.isfinite(sheep[s, 1])):
            return NOT_FINITE, rows
    unique_index = np.empty(n, np.int64)
    k = 0
    for i in range(n):
        seen = False
        for j in range(k):
            u = unique_index[j]
            if herders[u, 0] == herders[i, 0] and herders[u, 1] == herders[i, 1]:
                seen = True
                break
        if not seen:
            unique_index[k] = i
            k += 1
    if k < 3:
        return TOO_FEW, rows
    px = np.empty(k)
    py = np.empty(k)
    for j in range(k):
        px[j] = herders[unique_index[j], 0]
        py[j] = herders[unique_index[j], 1]
    for s in range(m):
        best = np.inf
        for h in range(k):
            dx, dy = sheep[s, 0] - px[h], sheep[s, 1] - py[h]
            best = min(best, np.sqrt(dx * dx + dy * dy))
        rows[s, DISTANCE] = best
        rows[s, CHAIN_LEN] = 0
    tri = np.empty((max(2 * k - 5, 1), 3), np.int64)
    owner = np.empty(k * k, np.int64)
    count = triangulate(px, py, tri, owner)
    if count < 0:
        return FAILED, rows
    if count == 0:
        return COLLINEAR, rows
    weight = np.full(k * k, np.inf)
    edge_weights(px, py, tri, owner, count, k, weight)
    birth = np.empty(count)
    _hole_births(tri, owner, weight, count, k, birth)
    cycles = np.empty((k, k), np.int64)
    cycle_len = np.empty(k, np.int64)
    for s in range(m):
        x0, y0 = sheep[s, 0], sheep[s, 1]
        d = rows[s, DISTANCE]
        if d == 0.0:
            rows[s, CODE] = ON_HERDER
            continue
        t = _locate(px, py, tri, count, x0, y0)
        if t < 0:
            rows[s, CODE] = OUTSIDE_HULL
            continue
        n_cycles = _hole_cycles(px, py, tri, owner, weight, birth, count, k, t, cycles, cycle_len)
        g = -1
        for c in range(n_cycles):
            if _inside(px, py, cycles[c], cycle_len[c], x0, y0):
                g = c
                break
        if g < 0:
            for c in range(n_cycles):
                if _edge_distance(px, py, cycles[c], cycle_len[c], x0, y0) <= _ON_EDGE * (1.0 + d):
                    g = c
                    break
        if g < 0:
            rows[s, CODE] = ON_HOLE_BOUNDARY
            continue
        cycle, length = cycles[g], cycle_len[g]
        longest, longest_len = 0, -1.0
        for i in range(length):
            a, b = cycle[i - 1] if i > 0 else cycle[length - 1], cycle[i]
            dx, dy = px[b] - px[a], py[b] - py[a]
            segment = np.sqrt(dx * dx + dy * dy)
            if segment > longest_len:
                longest, longest_len = i, segment
        w = longest_len / 2.0
        rows[s, WIDTH] = w
        lowest = 0
        for i in range(length):
            if cycle[i] < cycle[lowest]:
                lowest = i
        for i in range(length):
            rows[s, CHAIN + i] = unique_index[cycle[(lowest + i) % length]]
        rows[s, CHAIN_LEN] = length
        rows[s, WEAK_A] = unique_index[cycle[longest - 1] if longest > 0 else cycle[length - 1]]
        rows[s, WEAK_B] = unique_index[cycle[longest]]
        if d > w:
            rows[s, CODE] = CAGED
        elif _edge_distance(px, py, cycle, length, x0, y0) <= _ON_EDGE * (1.0 + w):
            rows[s, CODE] = ON_SEGMENT
        else:
            rows[s, CODE] = TOO_CLOSE
    return CAGED, rows


@njit
def min_cage_margin(herders, sheep):
    """
    (all caged, smallest margin d - omega over the sheep [m]) for herders (n, 2).

    The planner's question about a configuration, without result objects: False with
    nan when some sheep is not caged, False with -inf for a case only the gudhi path
    decides (then ask ``verify_cage``).
    """
    status, rows = verify_packed(herders, sheep)
    if status != CAGED:
        return False, -np.inf
    smallest = np.inf
    for s in range(sheep.shape[0]):
        if rows[s, CODE] != CAGED:
            return False, np.nan
        smallest = min(smallest, rows[s, DISTANCE] - rows[s, WIDTH])
    return sheep.shape[0] > 0, smallest


KERNELS = (verify_packed, min_cage_margin)


def warm_up() -> None:
    """Compile (or load from numba's cache) this module's kernels."""
    herders = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 1.0], [0.5, -1.0]])
    verify_packed(herders, np.array([[0.5, 0.3]]))
    min_cage_margin(herders, np.array([[0.5, 0.3]]))
