"""
Greedy shortcuts of a found path (the guided planner's last step), compiled with numba.

From each kept node the path jumps to the farthest of the next 32, 16, 8, 4, 2 or 1 nodes whose
direct edge passes AddVertex's checks with the whole motion free: the team motion
(compiled_motion.motion_free), then compiled_extension.safe_caging_end, the tree's own test:
Proposition 2 at full herder speed with the step slack, the wear floor, the sheep predicted along
the new path, and the cage at the end with the margin floor. A configuration the cage kernel
leaves to gudhi is refused: the original edges stand there. Metres throughout.
"""

from __future__ import annotations

from herding_planner.jit import njit
from herding_planner.planning.compiled_extension import (
    largest_displacement,
    ORIGIN_X,
    ORIGIN_Y,
    RADIUS,
    RESOLUTION,
    safe_caging_end,
)
from herding_planner.planning.compiled_motion import motion_free
import numpy as np


@njit
def shortcut_edge(c0, f0, margin0, c1, walls, safe_grid, params):
    """(ok, sheep at c1, margin at c1) of the direct edge c0 -> c1 from sheep f0."""
    if not motion_free(
        c0, c1, walls, params[RADIUS], safe_grid, params[ORIGIN_X], params[ORIGIN_Y],
        params[RESOLUTION],
    ):
        return False, f0, 0.0
    eps_r = largest_displacement(c0, c1)
    if eps_r <= 0.0:
        return False, f0, 0.0
    return safe_caging_end(c0, f0, margin0, c1, eps_r, params)


@njit
def shortcut(configs, sheep, margins, walls, safe_grid, params):
    """
    Shortcut the path (configs (L, n, 2), sheep (L, m, 2), margins (L,)).

    Returns (count, configs, sheep, margins) of the kept nodes, the sheep predicted anew along
    them; count 0 when some node cannot even reach the next one under the new predictions.
    """
    length = configs.shape[0]
    kept_c = np.empty_like(configs)
    kept_f = np.empty_like(sheep)
    kept_m = np.empty(length)
    kept_c[0], kept_f[0], kept_m[0] = configs[0], sheep[0], margins[0]
    count, i, last = 1, 0, length - 1
    while i < last:
        moved = False
        for jump in (32, 16, 8, 4, 2, 1):
            j = i + jump
            if j > last:
                continue
            ok, f1, m1 = shortcut_edge(
                kept_c[count - 1], kept_f[count - 1], kept_m[count - 1], configs[j], walls,
                safe_grid, params,
            )
            if ok:
                kept_c[count], kept_f[count], kept_m[count] = configs[j], f1, m1
                count += 1
                i = j
                moved = True
                break
        if not moved:
            return 0, kept_c[:1], kept_f[:1], kept_m[:1]
    return count, kept_c[:count], kept_f[:count], kept_m[:count]


KERNELS = (shortcut_edge, shortcut)


def warm_up() -> None:
    """Compile (or load from numba's cache) this module's kernels."""
    from herding_planner.planning.compiled_extension import PARAMS, STEP_FRACTION

    angles = np.arange(4) * np.pi / 2
    start = np.c_[np.cos(angles), np.sin(angles)]
    configs = np.stack([start, start + 0.01, start + 0.02])
    sheep = np.zeros((3, 1, 2))
    params = np.zeros(PARAMS)
    params[STEP_FRACTION], params[RADIUS], params[RESOLUTION] = 0.9, 0.1, 0.1
    walls = np.array([[5.0, -5.0, 5.0, 5.0]])
    shortcut(configs, sheep, np.full(3, 0.5), walls, np.zeros((0, 0)), params)
    shortcut(configs, sheep, np.full(3, 0.5), walls, np.ones((4, 4)), params)
