"""
Safely connected moves between cages (paper section 8, Proposition 2, Remark 1, Algorithm 7).

During a herding phase the herders move from configuration c0 to c1 while every sheep
may move anywhere at speed at most v_s. Proposition 2: no sheep escapes if

    d_c0(s0) - omega(g0) > (v_s + 2 v_r) T,

or, with the displacements eps_r = v_r T (the largest herder displacement of the
move) and eps_s = v_s T (Remark 1),

    d_c0(s0) - omega(g0) > eps_s + 2 eps_r,

for every sheep s0 with its caging chain g0 at c0. The left side is the sheep's cage
*margin*. Units: metres, seconds, metres per second.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from herding_planner.caging.cage_verification import CageReport, verify_cage
from herding_planner.caging.points import as_points, non_negative, positive
from herding_planner.caging.potential import DEFAULT_POTENTIAL, DistancePotential
import numpy as np
from numpy.typing import ArrayLike


def max_displacement(c0: ArrayLike, c1: ArrayLike) -> float:
    """eps_r: the largest straight-line herder displacement from c0 to c1 [m]."""
    c0 = as_points(c0, 'c0')
    c1 = as_points(c1, 'c1')
    if c0.shape != c1.shape:
        raise ValueError(f'c0 and c1 must hold the same herders, got {c0.shape} and {c1.shape}')
    return float(np.max(np.linalg.norm(c1 - c0, axis=1))) if len(c0) else 0.0


def is_safe_step(margin: float, herder_displacement: float, sheep_displacement: float) -> bool:
    """Remark 1: margin > eps_s + 2 eps_r (strict)."""
    return margin > sheep_displacement + 2.0 * herder_displacement


def longest_safe_phase_at_speed(margin: float, herder_speed: float, sheep_speed: float) -> float:
    """
    Proposition 2 at constant speeds: the herding phase must be shorter than this [s].

    The bound is strict: T < margin / (v_s + 2 v_r). Zero when the margin is not positive.
    """
    positive(herder_speed, 'herder_speed')
    non_negative(sheep_speed, 'sheep_speed')
    return max(0.0, margin) / (sheep_speed + 2.0 * herder_speed)


def largest_safe_displacement(margin: float, duration: float, sheep_speed: float) -> float:
    """Remark 1 with T fixed: every herder must move less than this [m] (strict)."""
    non_negative(duration, 'duration')
    non_negative(sheep_speed, 'sheep_speed')
    return max(0.0, (margin - sheep_speed * duration) / 2.0)


@dataclass(frozen=True)
class MoveSafety:
    """How a move c0 -> c1 stands against Proposition 2 for the sheep measured at c0."""

    safe: bool
    max_displacement: float  # eps_r [m]
    min_margin: float  # min over sheep of d_c0(s0) - omega(g0) [m]
    sheep_travel: float  # eps_s when the move is made at full herder speed [m]
    shortest_phase: float  # eps_r / v_r: the move at full herder speed [s]
    longest_phase: float  # sup of safe durations T for this move [s]; 0 if none
    reason: str = ''

    @property
    def slack(self) -> float:
        """Margin - (eps_s + 2 eps_r) at full herder speed [m]; > 0 when safe."""
        return self.min_margin - 2.0 * self.max_displacement - self.sheep_travel


def check_move(
    c0: ArrayLike,
    c1: ArrayLike,
    sheep0: ArrayLike,
    herder_speed: float,
    sheep_speed: float,
    potential: DistancePotential = DEFAULT_POTENTIAL,
    report: CageReport | None = None,
) -> MoveSafety:
    """
    Check whether the move c0 -> c1 is safe for sheep at ``sheep0``, and how long it may take.

    The herders need at least eps_r / v_r to cover the move; the sheep then travel
    eps_s = v_s T, so a duration T is safe while margin > v_s T + 2 eps_r, i.e. for
    eps_r / v_r <= T < (margin - 2 eps_r) / v_s. The move is safe when that window is
    not empty (at full speed: Algorithm 7's test, with v_s instead of Remark 1's
    v_s <= v_r shortcut). ``report`` may pass an existing verification of (c0, sheep0).
    """
    positive(herder_speed, 'herder_speed')
    non_negative(sheep_speed, 'sheep_speed')
    eps_r = max_displacement(c0, c1)
    if report is None:
        report = verify_cage(c0, sheep0, potential)
    shortest = eps_r / herder_speed
    margin = report.min_margin
    sheep_travel = sheep_speed * shortest
    if not report.all_caged:
        first = next((s for s in report.sheep if not s.caged), None)
        why = f'c0 does not cage every sheep ({first.reason})' if first else 'there are no sheep'
        return MoveSafety(False, eps_r, margin, sheep_travel, shortest, 0.0, why)
    room = margin - 2.0 * eps_r
    if room <= 0:
        longest = 0.0
    else:
        longest = room / sheep_speed if sheep_speed > 0 else math.inf
    if is_safe_step(margin, eps_r, sheep_travel):
        return MoveSafety(True, eps_r, margin, sheep_travel, shortest, longest)
    return MoveSafety(
        False,
        eps_r,
        margin,
        sheep_travel,
        shortest,
        longest,
        (
            f'margin {margin:.3g} m is not above eps_s + 2 eps_r = '
            f'{sheep_travel + 2 * eps_r:.3g} m (largest herder move {eps_r:.3g} m)'
        ),
    )


def are_safely_connected(
    c0: ArrayLike,
    c1: ArrayLike,
    sheep0: ArrayLike,
    herder_speed: float,
    sheep_speed: float,
    potential: DistancePotential = DEFAULT_POTENTIAL,
) -> bool:
    """Algorithm 7 (AreSafelyConnected) with Proposition 2's speeds."""
    return check_move(c0, c1, sheep0, herder_speed, sheep_speed, potential).safe
