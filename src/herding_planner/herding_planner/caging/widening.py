"""
The widening move.

A small move of the herders that widens a cage's margin for the sheep where they are.

A cage whose margin has worn down (the sheep wandered off its centre, or it was
acquired below d_CSM) makes a poor start: every step is bounded by the margin
(safe_moves, Proposition 2), so a path from it creeps in millimetre steps. The move
here climbs the margin

    margin(c) = min over sheep y of d_c(y) - omega(g_y)

(cage_verification) with the sheep held where they are. Each sheep's margin is its
distance to the nearest herder minus half the longest segment of its caging chain: a
minimum and a maximum of herder distances, smooth in the herder positions away from
ties. The move solves the linear programme of that max-min problem about the current
configuration (every herder near-nearest to a sheep and every segment near-longest in
its chain linearised, each herder within a box of half-diagonal ``max_step``), then
takes the widest collision-free cage along it at a few lengths, since the linearisation
holds only near the start.

This only chooses *where* to go. Whether a move is safe is not decided here: the
running system checks it against the measured sheep (mission/margin_recovery.py), the
planner like any edge of its tree (rrt_caging_planner.py). Metres; arrays (n, 2) of
herders, (m, 2) of sheep.
"""

from __future__ import annotations

from typing import NamedTuple

from herding_planner.caging.cage_verification import CageReport, verify_cage
from herding_planner.caging.points import as_points, positive
from herding_planner.caging.potential import DEFAULT_POTENTIAL, DistancePotential
from herding_planner.planning.team_motion import motion_is_free
from herding_planner.planning.workspace import Workspace
import numpy as np
from scipy.optimize import linprog

_LENGTHS = (1.0, 0.5, 0.25, 0.125)  # tried shares of the programme's move
_RETRIES = 3  # programmes solved, each without the herders the map blocked


class WideningMove(NamedTuple):
    configuration: np.ndarray  # c1 (n, 2)
    margin: float  # the cage margin at c1 for the sheep where they are [m]
    gain: float  # margin at c1 minus margin at c0 [m]


def caged_margin(
    herders: np.ndarray, sheep: np.ndarray, potential: DistancePotential = DEFAULT_POTENTIAL
) -> float:
    """Return the smallest margin over the sheep, -inf unless every sheep is caged [m]."""
    report = verify_cage(herders, sheep, potential)
    return report.min_margin if report.all_caged else -np.inf


def _widening_direction(herders, sheep, report, movable, max_step: float, in_place: bool = False):
    """
    Return the delta (n, 2) maximising the linearised smallest margin, or None.

    Every herder's move stays in a box of half-diagonal ``max_step`` (``in_place``: and the
    herders' mean move is zero); None if the programme has no solution.
    """
    n = len(herders)
    band = 2.0 * max_step  # ties within reach of one move are linearised as well
    rows, bounds = [], []
    for y, cage in zip(sheep, report.sheep):
        away = herders - y
        distance = np.linalg.norm(away, axis=1)
        near = np.flatnonzero(distance <= distance.min() + band)
        chain = list(cage.chain)
        segments = [
            (a, b, float(np.linalg.norm(herders[a] - herders[b])))
            for a, b in zip(chain, chain[1:] + chain[:1])
        ]
        longest = max(length for _, _, length in segments)
        for a, b, length in segments:
            if length < longest - 2.0 * band:
                continue
            along = (herders[a] - herders[b]) / length
            for i in near:
                # t <= d_i + u_i . D_i - (L_ab + w_ab . (D_a - D_b)) / 2
                row = np.zeros(2 * n + 1)
                row[2 * i: 2 * i + 2] -= away[i] / distance[i]
                row[2 * a: 2 * a + 2] += along / 2.0
                row[2 * b: 2 * b + 2] -= along / 2.0
                row[-1] = 1.0
                rows.append(row)
                bounds.append(distance[i] - length / 2.0)
    box = max_step / np.sqrt(2.0)
    limits = [(-box, box) if movable[k // 2] else (0.0, 0.0) for k in range(2 * n)] + [
        (None, None)
    ]
    objective = np.zeros(2 * n + 1)
    objective[-1] = -1.0
    centroid = None
    if in_place:
        centroid = np.zeros((2, 2 * n + 1))
        centroid[0, 0: 2 * n: 2] = centroid[1, 1: 2 * n: 2] = 1.0
    solution = linprog(
        objective,
        A_ub=np.array(rows),
        b_ub=np.array(bounds),
        bounds=limits,
        method='highs',
        A_eq=centroid,
        b_eq=None if centroid is None else np.zeros(2),
    )
    if not solution.success:
        return None
    return solution.x[:-1].reshape(n, 2)


# A widening move must gain this much margin [m]. Moving every herder by at most b changes
# the margin by at most 2 b (b for the nearest herder, b for half the longest segment).
MIN_GAIN = 1e-3


def widening_move(
    herders,
    sheep,
    max_step: float,
    workspace: Workspace,
    movable=None,
    min_gain: float = MIN_GAIN,
    potential: DistancePotential = DEFAULT_POTENTIAL,
    report: CageReport | None = None,
    in_place: bool = False,
) -> WideningMove | None:
    """
    Return the move (every herder at most ``max_step`` [m]) that widens the margin most.

    None if none gains ``min_gain`` [m] (the cage is as wide as small moves make it, or the
    flock is not caged now).

    ``movable``: (n,) booleans, the herders that may move (default all); the others
    keep their places. The move is collision-free with the map and keeps the herders
    two robot radii apart (team_motion.motion_is_free). ``report`` may pass an existing
    verification of (herders, sheep). ``in_place``: the herders' centroid stays where it
    is, so the move reshapes the cage without carrying it (for sheep that move with the
    cage, as the planner predicts them, it gains what it gains for sheep held still).
    """
    herders = as_points(herders, 'herders')
    sheep = as_points(sheep, 'sheep')
    positive(max_step, 'max_step')
    movable = (
        np.ones(len(herders), dtype=bool) if movable is None else np.asarray(movable, dtype=bool)
    )
    if report is None:
        report = verify_cage(herders, sheep, potential)
    if not report.all_caged or not movable.any():
        return None
    best = None
    movable = movable.copy()
    for _ in range(_RETRIES):
        direction = _widening_direction(herders, sheep, report, movable, max_step, in_place)
        if direction is None or not np.any(direction):
            return best
        for share in _LENGTHS:
            c1 = herders + share * direction
            margin = caged_margin(c1, sheep, potential)
            if (
                margin - report.min_margin >= min_gain
                and (best is None or margin > best.margin)
                and motion_is_free(workspace, herders, c1)
            ):
                best = WideningMove(c1, margin, margin - report.min_margin)
        if best is not None:
            return best
        # The programme does not see the map: herders whose move runs into it keep their
        # places, and the others try again.
        moving = np.flatnonzero(np.any(direction != 0.0, axis=1))
        blocked = moving[
            ~workspace.lines_free(herders[moving], herders[moving] + direction[moving])
        ]
        if len(blocked) == 0:
            return None  # not the map but the herders' spacing, or no gain at all
        movable[blocked] = False
        if not movable.any():
            return None
    return best
