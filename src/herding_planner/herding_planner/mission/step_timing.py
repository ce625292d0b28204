"""
How long a herding phase may last, and whether the herders follow their partial moves.

No ROS. Metres, seconds, metres per second.
"""

from __future__ import annotations

from dataclasses import dataclass

from herding_planner.caging.cage_verification import verify_cage
from herding_planner.caging.safe_moves import check_move, max_displacement
from herding_planner.mission.mission_state import MIN_PROGRESS, MissionConfig
import numpy as np


def herding_duration(move, slack: float, config: MissionConfig, sheep_age: float) -> float | None:
    """
    Return T of a herding phase for a safe move, or None if no T keeps ``slack`` [m].

    ``move`` is safe_moves.check_move's result.

    Proposition 2 with the slack: margin - 2 eps_r - v_s (age + T) > slack, for the phase as
    it is commanded (the herders' settling time included), not only for the move at full
    speed; ``sheep_age`` is the measured sheep poses' (they may have wandered since).
    """
    shortest = move.shortest_phase
    longest = (
        move.min_margin - 2.0 * move.max_displacement - slack
    ) / config.sheep_speed - sheep_age
    if longest <= shortest:
        return None
    return min(shortest + config.settle_time, shortest + 0.9 * (longest - shortest))


def wear_limited_duration(
    c1,
    sheep,
    duration: float,
    shortest: float,
    keep: float,
    config: MissionConfig,
    sheep_age: float,
) -> float | None:
    """
    Return ``duration`` [s], shortened so that the sheep leave ``c1`` a margin of ``keep``.

    Wherever the sheep run at v_s from their measured places (``sheep_age`` old) in the
    phase, the cage ``c1`` keeps a margin of at least ``keep`` [m]; None if no phase longer
    than ``shortest`` (the move at full speed) does. ``keep`` 0: ``duration`` as it is.
    """
    if keep <= 0.0:
        return duration
    report = verify_cage(c1, sheep)
    if not report.all_caged:
        return None
    longest = (report.min_margin - keep) / config.sheep_speed - sheep_age
    if longest <= shortest:
        return None
    return min(duration, shortest + 0.9 * (longest - shortest))


class PartialStepWatch:
    """
    Partial moves of one path step that the herders did not follow.

    Each left every herder within ``MIN_PROGRESS`` of where it stood (they stand within their
    controllers' arrival tolerance of the target, or are blocked).
    """

    def __init__(self, max_in_a_row: int):
        self.max_in_a_row = max_in_a_row
        self._last: tuple[int, np.ndarray] | None = (
            None  # (path index, the team's positions when sent)
        )
        self._unfollowed = 0

    def reset(self) -> None:
        self._last, self._unfollowed = None, 0

    def not_followed(self, path_index: int, c0) -> bool:
        """
        Count a partial move of step ``path_index`` the herders, now at ``c0``, did not follow.

        True once more than ``max_in_a_row`` in a row were not (then it starts over).
        """
        last = self._last
        if (
            last is not None
            and last[0] == path_index
            and last[1].shape == c0.shape
            and np.max(np.hypot(*(c0 - last[1]).T)) < MIN_PROGRESS
        ):
            self._unfollowed += 1
        else:
            self._unfollowed = 0
        if self._unfollowed > self.max_in_a_row:
            self.reset()
            return True
        return False

    def sent(self, path_index: int, c0, partial: bool) -> None:
        """Count a move of step ``path_index`` sent from ``c0``; a full one clears the count."""
        if partial:
            self._last = (path_index, np.array(c0, dtype=float))
        else:
            self.reset()


def arrived(targets, herders, tolerance: float) -> bool:
    """Every herder within ``tolerance`` [m] of its target (an acquisition ends early)."""
    return targets is not None and bool(np.all(np.hypot(*(targets - herders).T) <= tolerance))


STEP_FRACTIONS = (1.0, 0.5, 0.25)  # of a path step, tried in turn when the full one is unsafe
# A partial move uses this share of the largest displacement Proposition 2 allows: the
# rest leaves the phase time to settle (at the bound, T is the move at full speed).
PARTIAL_SHARE = 0.8


def largest_safe_fraction(
    margin: float, full_displacement: float, slack: float, config: MissionConfig, sheep_age: float
) -> float:
    """
    Return the share of a move of ``full_displacement`` [m] whose phase keeps ``slack``.

    ``full_displacement`` is the largest herder's. The share is herding_duration's window,
    eps_r < (margin - slack - v_s age) / (2 + v_s / v_r), with PARTIAL_SHARE of it used; 0 if
    none.
    """
    if full_displacement <= 0:
        return 1.0
    room = (margin - slack - config.sheep_speed * sheep_age) / (
        2.0 + config.sheep_speed / config.herder_speed
    )
    return max(0.0, PARTIAL_SHARE * room / full_displacement)


@dataclass(frozen=True)
class StepChoice:
    """The move to send toward the next path configuration, or why there is none."""

    configuration: np.ndarray | None  # (k, 2) targets of the team, None if no safe move
    fraction: float = 0.0  # of the path step
    duration: float = 0.0  # T of the herding phase [s]
    not_caged: str = ''  # the measured flock is not caged: why
    why_unsafe: str = ''  # no fraction is safe: the last one's reason


def choose_step(
    c0, target, sheep, slack: float, config: MissionConfig, sheep_age: float
) -> StepChoice:
    """
    Choose the longest move from the measured ``c0`` toward ``target`` that is safe.

    Safe: Proposition 2 allows it for the measured ``sheep`` with ``slack``, and the wear
    floor (wear_limited_duration) does. The full move, else the largest share of it the measured
    margin allows (largest_safe_fraction), else a half or a quarter of it; never a partial
    move of MIN_PROGRESS or less (the herders would not follow it).
    """
    report = verify_cage(c0, sheep)
    largest = largest_safe_fraction(
        report.min_margin, max_displacement(c0, target), slack, config, sheep_age
    )
    fractions = [1.0] + [f for f in (min(largest, 1.0),) if STEP_FRACTIONS[-1] <= f < 1.0]
    fractions += [f for f in STEP_FRACTIONS[1:] if f < fractions[-1]]
    move, worn, keep = None, False, config.kept_margin(report.min_margin)
    for fraction in fractions:
        c1 = c0 + fraction * (target - c0)
        if fraction < 1.0 and max_displacement(c0, c1) <= MIN_PROGRESS:
            return StepChoice(
                None,
                why_unsafe=f'its safe part is {MIN_PROGRESS * 1e3:g} mm or less, too short for '
                f'the herders to follow',
            )
        move = check_move(c0, c1, sheep, config.herder_speed, config.sheep_speed, report=report)
        if not move.safe and 'does not cage' in move.reason:
            return StepChoice(None, not_caged=move.reason)
        duration = herding_duration(move, slack, config, sheep_age)
        if move.safe and duration is not None:
            duration = wear_limited_duration(
                c1, sheep, duration, move.shortest_phase, keep, config, sheep_age
            )
            if duration is not None:
                return StepChoice(c1, fraction, duration)
            worn = True
    if worn:
        return StepChoice(
            None, why_unsafe=f'the flock could wear the cage below {keep:.3f} m in any share of it'
        )
    return StepChoice(
        None,
        why_unsafe=move.reason
        or (
            f'slack {move.slack:.3f} m at full speed leaves no phase '
            f"above the path's slack {slack} m"
        ),
    )
