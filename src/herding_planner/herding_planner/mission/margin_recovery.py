"""
Margin recovery: widening a worn cage in place before the mission plans from it.

A cage whose margin has worn down makes a poor start for the RRT caging planner (every
step is bounded by the margin, Proposition 2), so the running system first reshapes it
with widening moves (caging/widening.py), each checked against the measured sheep with
Proposition 2 like a path step (and, with a wear floor, cut so that it gains more than
the flock can take back in its phase); a cage too thin for any such move is held for the
flock to settle. Metres, seconds; arrays (n, 2) of herders, (m, 2) of sheep.
"""

from __future__ import annotations

from dataclasses import dataclass

from herding_planner.caging.cage_verification import CageReport
from herding_planner.caging.safe_moves import check_move, max_displacement
from herding_planner.caging.widening import MIN_GAIN, widening_move
from herding_planner.mission.mission_state import (
    EventKind,
    MIN_PROGRESS,
    MissionConfig,
    PLANNING_ROOM,
)
from herding_planner.mission.step_timing import herding_duration, wear_limited_duration
from herding_planner.planning.workspace import Workspace
import numpy as np


@dataclass(frozen=True)
class WideningAction:
    """
    What to do with a measured cage before planning.

    Nothing (wide enough, or as wide as moves make it), a widening move as a herding phase of
    ``duration``, or a hold for the flock to settle (too thin to move or to plan from).
    """

    kind: str  # "none", "move" or "hold"
    configuration: np.ndarray | None = None
    duration: float = 0.0  # [s]
    why: str = ''

    def event(self, margin: float, wanted: float) -> tuple[EventKind, str]:
        """Return the mission event that starts a streak of such actions (margin, wanted [m])."""
        if self.kind == 'hold':
            return (
                EventKind.SETTLING,
                f'{self.why}: holding for the flock to settle before planning',
            )
        return (
            EventKind.WIDENING,
            f'widening the cage before planning (margin {margin:.3f} m, wanted {wanted} m)',
        )


def next_widening(
    c0,
    sheep,
    report: CageReport,
    config: MissionConfig,
    sheep_age: float,
    workspace: Workspace,
    movable,
) -> WideningAction:
    """
    Return one widening move of the cage ``c0`` if it is below ``recovery_margin``.

    ``c0`` is measured, ``report`` its verification; the move is checked like a path step
    with ``step_slack`` alone.
    """
    cfg = config
    if not report.all_caged or report.min_margin >= cfg.recovery_margin:
        return WideningAction('none')
    # The largest eps_r with eps_r / v_r < T_max (step_timing.herding_duration), a little
    # inside it.
    budget = 0.9 * (
        (report.min_margin - cfg.step_slack - cfg.sheep_speed * sheep_age)
        / (2.0 + cfg.sheep_speed / cfg.herder_speed)
    )
    # No move this short can widen the cage.
    move = (
        widening_move(c0, sheep, budget, workspace, movable=movable, report=report)
        if 2.0 * budget >= MIN_GAIN and budget > MIN_PROGRESS
        else None
    )
    if move is not None and max_displacement(c0, move.configuration) <= MIN_PROGRESS:
        move = None  # the herders would not follow it
    duration = None
    if move is not None:
        safety = check_move(
            c0, move.configuration, sheep, cfg.herder_speed, cfg.sheep_speed, report=report
        )
        duration = (
            herding_duration(safety, cfg.step_slack, cfg, sheep_age) if safety.safe else None
        )
        if (
            duration is not None
        ):  # with a wear floor: it must gain more than the flock can take back
            duration = wear_limited_duration(
                move.configuration,
                sheep,
                duration,
                safety.shortest_phase,
                cfg.kept_margin(report.min_margin),
                cfg,
                sheep_age,
            )
    if duration is None:
        if report.min_margin > cfg.step_slack + PLANNING_ROOM:
            return WideningAction('none')  # as wide as moves make it, and wide enough to plan from
        # Too thin to move or to plan from: the still herders repel the flock towards the
        # cage's middle, which widens it.
        return WideningAction(
            'hold',
            why=f'cage too thin to widen or plan from (margin {report.min_margin:.3f} m, '
            f'sheep poses {sheep_age:.2f} s old)',
        )
    return WideningAction('move', move.configuration, duration)
