"""
The Delaunay triangulation of a few points, compiled with numba.

Step 1 of the compiled cage verification (compiled_cage.py): a sweep in x order, then Lawson flips
until every interior edge is locally Delaunay. Cocircular points, where the triangulation is not
unique, may end with either diagonal. Where floating point leaves an orientation undecided the
functions say so, and the caller takes the gudhi path. Units: those of the points.
"""

from __future__ import annotations

from herding_planner.jit import njit
import numpy as np

_INCIRCLE_TOL = 1e-13  # relative: a fourth point this near the circle counts as on it
_ORIENT_TOL = 1e-12  # relative: an orientation this near zero is not trusted


@njit
def orient(px, py, a, b, c):
    return (px[b] - px[a]) * (py[c] - py[a]) - (py[b] - py[a]) * (px[c] - px[a])


@njit
def orient_error(px, py, a, b, c):
    """Return a bound on orient's rounding error, generously above the true one (~3e-16 x this)."""
    return _ORIENT_TOL * (
        abs((px[b] - px[a]) * (py[c] - py[a])) + abs((py[b] - py[a]) * (px[c] - px[a]))
    )


@njit
def in_circle(px, py, a, b, c, d):
    """> 0 when d is clearly inside the circle through the counter-clockwise a, b, c."""
    adx, ady = px[a] - px[d], py[a] - py[d]
    bdx, bdy = px[b] - px[d], py[b] - py[d]
    cdx, cdy = px[c] - px[d], py[c] - py[d]
    alift, blift, clift = adx * adx + ady * ady, bdx * bdx + bdy * bdy, cdx * cdx + cdy * cdy
    det = (
        alift * (bdx * cdy - cdx * bdy)
        + blift * (cdx * ady - adx * cdy)
        + clift * (adx * bdy - bdx * ady)
    )
    bound = (
        alift * (abs(bdx * cdy) + abs(cdx * bdy))
        + blift * (abs(cdx * ady) + abs(adx * cdy))
        + clift * (abs(adx * bdy) + abs(bdx * ady))
    )
    return det - _INCIRCLE_TOL * bound


@njit
def set_triangle(tri, owner, k, t, a, b, c):
    tri[t, 0], tri[t, 1], tri[t, 2] = a, b, c
    owner[a * k + b] = t
    owner[b * k + c] = t
    owner[c * k + a] = t


@njit
def triangulate(px, py, tri, owner):
    """
    Delaunay triangles (counter-clockwise) of k distinct points into ``tri``.

    ``owner[a * k + b]`` is the triangle with the directed edge a -> b, or -1.
    Returns the number of triangles, 0 if the points are collinear, -1 on failure.
    """
    k = px.shape[0]
    owner[:] = -1
    order = np.argsort(px, kind='mergesort')
    for i in range(1, k):  # ties in x by y (insertion sort: k is small)
        j = i
        while j > 0 and px[order[j - 1]] == px[order[j]] and py[order[j - 1]] > py[order[j]]:
            order[j - 1], order[j] = order[j], order[j - 1]
            j -= 1
    first = -1
    for j in range(2, k):
        if abs(orient(px, py, order[0], order[1], order[j])) > orient_error(
            px, py, order[0], order[1], order[j]
        ):
            first = j
            break
    if first < 0:
        return 0
    apex = order[first]
    count = 0
    hull = np.empty(k, np.int64)
    left = orient(px, py, order[0], order[1], apex) > 0.0
    for i in range(first - 1):  # the collinear run, fanned to the apex
        a, b = order[i], order[i + 1]
        if left:
            set_triangle(tri, owner, k, count, a, b, apex)
        else:
            set_triangle(tri, owner, k, count, b, a, apex)
        count += 1
    size = first + 1
    if left:
        for i in range(first):
            hull[i] = order[i]
        hull[first] = apex
    else:
        hull[0] = order[0]
        hull[1] = apex
        for i in range(first - 1):
            hull[2 + i] = order[first - 1 - i]
    new_hull = np.empty(k, np.int64)
    visible = np.empty(k, np.bool_)
    for idx in range(first + 1, k):
        p = order[idx]
        seen = 0
        for i in range(size):
            a, b = hull[i], hull[(i + 1) % size]
            o = orient(px, py, a, b, p)
            if o != 0.0 and abs(o) <= orient_error(px, py, a, b, p):
                return -1  # floating point cannot tell the side
            visible[i] = o < 0.0
            if visible[i]:
                seen += 1
        if seen == 0:
            return -1
        start = -1  # first visible edge after an invisible one
        for i in range(size):
            if visible[i] and not visible[(i - 1) % size]:
                if start >= 0:
                    return -1  # not one run of visible edges
                start = i
        if start < 0:
            return -1
        for j in range(seen):
            i = (start + j) % size
            if not visible[i]:
                return -1
            set_triangle(tri, owner, k, count, hull[(i + 1) % size], hull[i], p)
            count += 1
        # hull: ..., hull[start], p, hull[start + seen], ...
        m = 0
        for j in range(size - seen + 1):
            new_hull[m] = hull[(start + seen + j) % size]
            m += 1
        new_hull[m] = p
        m += 1
        size = m
        hull[:size] = new_hull[:size]
    if not flip_to_delaunay(px, py, tri, owner, count, k):
        return -1
    for t in range(count):  # every triangle surely counter-clockwise
        a, b, c = tri[t, 0], tri[t, 1], tri[t, 2]
        if orient(px, py, a, b, c) <= orient_error(px, py, a, b, c):
            return -1
    return count


@njit
def third(tri, t, a, b):
    for e in range(3):
        v = tri[t, e]
        if v != a and v != b:
            return v
    return -1


@njit
def flip_to_delaunay(px, py, tri, owner, count, k):
    flips, cap = 0, 4 * k * k
    changed = True
    while changed:
        changed = False
        for t in range(count):
            e = 0
            while e < 3:
                a, b, c = tri[t, e], tri[t, (e + 1) % 3], tri[t, (e + 2) % 3]
                u = owner[b * k + a]
                if u >= 0:
                    d = third(tri, u, a, b)
                    if (
                        in_circle(px, py, a, b, c, d) > 0.0
                        and orient(px, py, a, d, c) > orient_error(px, py, a, d, c)
                        and orient(px, py, d, b, c) > orient_error(px, py, d, b, c)
                    ):
                        owner[a * k + b] = -1
                        owner[b * k + a] = -1
                        set_triangle(tri, owner, k, t, a, d, c)
                        set_triangle(tri, owner, k, u, d, b, c)
                        flips += 1
                        if flips > cap:
                            return False
                        changed = True
                        e = 0
                        continue
                e += 1
    return True
