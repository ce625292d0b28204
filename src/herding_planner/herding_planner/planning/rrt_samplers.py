"""
Where the RRT caging planner samples.

Strategies beside its one search core (compiled_search.py), compiled with numba. Each returns the
configuration (n, 2) to extend the tree towards; every edge towards it passes the core's one
admission test (compiled_extension.admit), whichever sampler chose it.

* ``paper_sample``: Algorithm 4 as published: a random tree node, then with
  probability 0.5 a random translation of it (shape kept) or a random perturbation
  (every herder moved in a random direction by less than margin / 2).
* ``guided_sample`` (ours): with probability ``guidance`` a cage ahead of the most
  advanced node along the flock's guidance path, or reshaped where the flock is; else
  the paper's sample.

Random numbers come pre-drawn from the planner's numpy generator: ``u`` holds
``draws_per_sample(n)`` uniforms in [0, 1), ``z`` one standard normal. Metres.
"""

from __future__ import annotations

from herding_planner.jit import njit
import numpy as np

# Settings of the samplers, indices into ``sampling``.
(
    DIAMETER,
    TRANSLATION,
    BAND,
    GUIDANCE,
    RELEASING,
    ROBOT_RADIUS,
    ORIGIN_X,
    ORIGIN_Y,
    RESOLUTION,
    MARGIN_FLOOR,
) = range(10)
SETTINGS = 10
_GUIDED_DRAWS = 6  # uniforms the guided choice uses before the paper's


def draws_per_sample(n: int) -> int:
    """Uniforms one sample may use for n herders."""
    return _GUIDED_DRAWS + 4 + 2 * n


@njit
def paper_sample(configs, margins, size, u, sampling):
    """
    Algorithm 4's sample.

    u[0] picks the node, u[1] translation or perturbation, u[2:4] the translation, u[4:4 + 2 n]
    the perturbation.
    """
    k = min(int(u[0] * size), size - 1)  # RandomFromTree
    out = configs[k].copy()
    n = out.shape[0]
    if u[1] < 0.5:  # RandomTranslation
        phi, length = 2 * np.pi * u[2], sampling[TRANSLATION] * u[3]
        for i in range(n):
            out[i, 0] += length * np.cos(phi)
            out[i, 1] += length * np.sin(phi)
        return out
    for i in range(n):  # RandomPerturbation
        phi, r = 2 * np.pi * u[4 + i], margins[k] / 2.0 * u[4 + n + i]
        out[i, 0] += r * np.cos(phi)
        out[i, 1] += r * np.sin(phi)
    return out


@njit
def _clearance_at(clearance, sampling, x, y):
    i = int(np.rint((x - sampling[ORIGIN_X]) / sampling[RESOLUTION]))
    j = int(np.rint((y - sampling[ORIGIN_Y]) / sampling[RESOLUTION]))
    return clearance[
        min(max(i, 0), clearance.shape[0] - 1), min(max(j, 0), clearance.shape[1] - 1)
    ]


@njit
def path_point(path_points, path_arclength, s):
    """Return the guidance path's point at arc length s (clamped to the path) [m]."""
    last = path_points.shape[0] - 1
    s = min(max(s, 0.0), path_arclength[last])
    k = min(max(np.searchsorted(path_arclength, s), 1), last) if last > 0 else 0
    a = path_points[k - 1] if k > 0 else path_points[0]
    b = path_points[k]
    span = path_arclength[k] - path_arclength[k - 1] if k > 0 else 0.0
    t = 0.0 if span == 0 else (s - path_arclength[k - 1]) / span
    return a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])


@njit
def smallest_cage_radius(sheep, n, diameter, robot_radius, floor):
    """
    Return the smallest regular n-gon about the flock worth sampling.

    Its margin at least the search's ``floor`` and a little more (a sheep ``spread`` off
    the centre keeps R (1 - sin(pi / n)) - spread), and neighbouring herders at least two
    robot radii apart: a smaller ring fails the floor, and in a gap narrower than it every
    ring drawn would.
    """
    m = sheep.shape[0]
    mx, my = 0.0, 0.0
    for s in range(m):
        mx += sheep[s, 0]
        my += sheep[s, 1]
    mx, my = mx / m, my / m
    spread = 0.0
    for s in range(m):
        spread = max(spread, np.sqrt((sheep[s, 0] - mx) ** 2 + (sheep[s, 1] - my) ** 2))
    return max(
        (spread + floor + 0.02 * diameter) / (1.0 - np.sin(np.pi / n)),
        1.05 * robot_radius / np.sin(np.pi / n),
    )


@njit
def cage_ahead(
    configs, sheep, progress, size, fixed, clearance, path_points, path_arclength, u, z, sampling
):
    """Return a cage ahead of the most advanced node along the path, or reshaped at the flock."""
    best = -np.inf
    for k in range(size):
        best = max(best, progress[k])
    if u[0] < 0.6:
        k = size - 1
        while progress[k] < best - 1e-9:
            k -= 1
    else:  # a node from the advancing band, so the search can back off a dead end
        in_band = 0
        for j in range(size):
            if progress[j] >= best - sampling[BAND]:
                in_band += 1
        pick = min(int(u[1] * in_band), in_band - 1)
        k = 0
        for j in range(size):
            if progress[j] >= best - sampling[BAND]:
                if pick == 0:
                    k = j
                    break
                pick -= 1
    full = configs[k]
    n_all = full.shape[0]
    n = 0
    for i in range(n_all):
        if not fixed[i]:
            n += 1
    c = np.empty((n, 2))
    j = 0
    for i in range(n_all):
        if not fixed[i]:
            c[j] = full[i]
            j += 1
    fx, fy = 0.0, 0.0
    for s in range(sheep.shape[1]):
        fx += sheep[k, s, 0]
        fy += sheep[k, s, 1]
    fx, fy = fx / sheep.shape[1], fy / sheep.shape[1]
    releasing = sampling[RELEASING] > 0.0
    diameter = sampling[DIAMETER]
    # Reshape where the flock is (a wider cage takes longer steps; when releasing, close
    # the cage about the flock inside the fixed herders) ...
    if releasing or u[2] < 0.3:
        centre_x, centre_y = fx, fy
    else:  # ... or move on along the path
        centre_x, centre_y = path_point(
            path_points, path_arclength, progress[k] + (0.2 + 0.8 * u[3]) * diameter
        )
    rel = np.empty((n, 2))
    if releasing or u[4] < 0.6:
        # The widest cage that fits here: a regular polygon about the flock (for a given
        # nearest-herder distance the round cage has the shortest chain), as large as the
        # start formation where there is room, smaller in a passage, herders in their
        # current cyclic order, turned a little at random.
        angles = np.empty(n)
        for i in range(n):
            angles[i] = np.arctan2(c[i, 1] - fy, c[i, 0] - fx)
        slots = np.empty(n)
        order = np.argsort(angles, kind='mergesort')
        for r in range(n):
            slots[order[r]] = 2 * np.pi * r / n
        sx, sy = 0.0, 0.0
        for i in range(n):
            sx += np.cos(angles[i] - slots[i])
            sy += np.sin(angles[i] - slots[i])
        phase = np.arctan2(sy / n, sx / n) + 0.15 * z
        smallest = smallest_cage_radius(
            sheep[k], n, diameter, sampling[ROBOT_RADIUS], sampling[MARGIN_FLOOR]
        )
        room = 0.9 * _clearance_at(clearance, sampling, centre_x, centre_y)
        for i in range(n_all):
            if fixed[i]:
                # A standing (failed) herder inside the ring would stand between the
                # others and the flock: draw the ring inside it.
                room = min(
                    room,
                    0.9 * np.sqrt((full[i, 0] - centre_x) ** 2 + (full[i, 1] - centre_y) ** 2),
                )
        radius = min(max(room, smallest), 0.5 * diameter)
        for i in range(n):
            rel[i, 0] = radius * np.cos(slots[i] + phase)
            rel[i, 1] = radius * np.sin(slots[i] + phase)
    else:  # or the node's own shape, carried along
        for i in range(n):
            rel[i, 0], rel[i, 1] = c[i, 0] - fx, c[i, 1] - fy
    # Herders still without room are pulled in towards the flock.
    scale = np.ones(n)
    need = 0.5 * sampling[RESOLUTION] + 1e-9
    for _ in range(8):
        tight = False
        for i in range(n):
            if (
                _clearance_at(
                    clearance,
                    sampling,
                    centre_x + rel[i, 0] * scale[i],
                    centre_y + rel[i, 1] * scale[i],
                )
                < need
            ):
                scale[i] *= 0.8
                tight = True
        if not tight:
            break
    out = full.copy()
    j = 0
    for i in range(n_all):
        if not fixed[i]:
            out[i, 0] = centre_x + rel[j, 0] * scale[j]
            out[i, 1] = centre_y + rel[j, 1] * scale[j]
            j += 1
    return out


@njit
def guided_sample(
    configs,
    sheep,
    margins,
    progress,
    size,
    fixed,
    clearance,
    path_points,
    path_arclength,
    u,
    z,
    sampling,
):
    """Return the guided sample with probability sampling[GUIDANCE], else the paper's."""
    if u[0] < sampling[GUIDANCE]:
        return cage_ahead(
            configs,
            sheep,
            progress,
            size,
            fixed,
            clearance,
            path_points,
            path_arclength,
            u[1:],
            z,
            sampling,
        )
    return paper_sample(configs, margins, size, u[_GUIDED_DRAWS:], sampling)
