"""
How a mission gets its cage (no ROS): keep the measured one, or drive to a new one.

* Every sheep already in the goal region: the mission is done.
* Re-forming after a failure, and the members still cage the flock with a margin above
  ``step_slack``: keep it; acquisition would open the cage while the herders regroup,
  the planner reshapes the one that holds instead.
* The measured cage holds with margin >= d_CSM: keep it.
* Otherwise Algorithm 1 (smallest cage) or 2 (fewest herders) with the available herders
  gives targets; if neither finds a cage but the flock is caged above ``step_slack``, keep
  that cage (the planner reshapes it on the way); else the mission fails.
"""

from __future__ import annotations

from dataclasses import dataclass

from herding_planner.caging.cage_acquisition import (
    acquire_fewest_herders,
    acquire_smallest_cage,
    AcquisitionProblem,
)
from herding_planner.caging.cage_verification import verify_cage
from herding_planner.mission.mission_state import EventKind, MissionConfig
from herding_planner.planning.maps import HerdingMap
import numpy as np


@dataclass(frozen=True)
class AcquisitionChoice:
    kind: str  # "finish", "keep" (plan from the measured cage) or "drive"
    reason: str  # the phase's reason (or the mission's end)
    text: str = ''  # the event's text
    event: EventKind | None = None  # for "keep"
    success: bool = False  # for "finish"
    team: tuple[int, ...] = ()  # for "drive": the herders that make the new cage
    targets: np.ndarray | None = None  # for "drive": every herder's target (the others hold)
    arrival_time: float = 0.0  # [s] for "drive"
    attempted: bool = False  # Algorithm 1 or 2 was run: one of the mission's max_acquisitions


def choose_acquisition(
    herders: np.ndarray,
    sheep: np.ndarray,
    members: list[int],
    available: list[int],
    reforming: bool,
    attempts: int,
    config: MissionConfig,
    herding_map: HerdingMap,
) -> AcquisitionChoice:
    """
    ``herders``.

    Every herder's measured position; ``members``: those that make the current cage;
    ``attempts``: acquisitions made so far in the mission.
    """
    cfg = config
    if herding_map.contains_goal(sheep).all():
        return AcquisitionChoice('finish', 'every sheep is in the goal region', success=True)
    report = verify_cage(herders[members], sheep)
    if report.all_caged and reforming and report.min_margin > cfg.step_slack:
        return AcquisitionChoice(
            'keep',
            're-forming the cage by planning',
            f're-forming from the cage that still holds (margin {report.min_margin:.3f} m)',
            EventKind.REFORMING,
        )
    if report.all_caged and report.min_margin >= cfg.safety_margin:
        return AcquisitionChoice(
            'keep',
            'cage acquired',
            f'already caged (margin {report.min_margin:.3f} m >= d_CSM {cfg.safety_margin} m)',
            EventKind.ALREADY_CAGED,
        )
    if attempts >= cfg.max_acquisitions:
        return AcquisitionChoice(
            'finish', f'cage not acquired after {cfg.max_acquisitions} attempts'
        )
    problem = AcquisitionProblem(
        herders[available],
        sheep,
        cfg.sheep_speed,
        cfg.herder_speed,
        cfg.safety_margin,
        herding_map.workspace,
    )
    plan = (
        acquire_smallest_cage(problem)
        if cfg.acquisition == 'smallest_cage'
        else acquire_fewest_herders(problem)
    )
    if not plan.feasible:
        if report.all_caged and report.min_margin > cfg.step_slack:
            return AcquisitionChoice(
                'keep',
                'caged below d_CSM',
                f'acquisition infeasible ({plan.reason}); the flock is caged (margin '
                f'{report.min_margin:.3f} m): herding with this cage',
                EventKind.CAGED_BELOW_D_CSM,
                attempted=True,
            )
        return AcquisitionChoice(
            'finish', f'cage acquisition infeasible: {plan.reason}', attempted=True
        )
    chosen = [available[i] for i in plan.herders]
    targets = herders.copy()
    targets[chosen] = plan.targets
    return AcquisitionChoice(
        'drive',
        'acquiring the cage',
        f'acquiring with {plan.team_size} herders, cage radius {plan.cage_radius:.2f} m, '
        f'arrival in {plan.arrival_time:.1f} s',
        team=tuple(sorted(chosen)),
        targets=targets,
        arrival_time=plan.arrival_time,
        attempted=True,
    )
