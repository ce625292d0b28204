"""
Independent re-verification of a planned caging path, step by step.

Checks every step of a :class:`~herding_planner.planning.rrt_caging_planner.PlanResult` again
with the caging core, without the planner's own shortcuts: the team motion is
collision-free, the move is safe for the sheep at its start (Proposition 2 through
:func:`~herding_planner.caging.safe_moves.check_move`), and the end configuration cages the
predicted sheep; and that it ends in the goal, unless it is a partial path (a release
or a receding-horizon step). Used by the tests. An independent judge:
it verifies cages through gudhi and motions through shapely, not the planner's compiled
kernels.
"""

from __future__ import annotations

from herding_planner.caging.cage_verification import verify_cage_reference
from herding_planner.caging.safe_moves import check_move
from herding_planner.planning.maps import HerdingMap
from herding_planner.planning.team_motion import motion_is_free_reference
import numpy as np


def path_problems(
    herding_map: HerdingMap,
    configurations: np.ndarray,
    sheep: np.ndarray,
    herder_speed: float,
    sheep_speed: float,
    goal_test: str = 'sheep',
    to_goal: bool = True,
) -> list[str]:
    """
    List every way the path breaks a rule (empty when it is a valid caging path).

    With ``to_goal`` False it need not end in the goal.
    """
    problems = []
    if len(configurations) == 0:
        return ['the path is empty']
    if not verify_cage_reference(configurations[0], sheep[0]).all_caged:
        problems.append('step 0: the start does not cage the sheep')
    for k in range(len(configurations) - 1):
        c0, c1 = configurations[k], configurations[k + 1]
        if not motion_is_free_reference(herding_map.workspace, c0, c1):
            problems.append(f'step {k}: the team motion collides')
        move = check_move(
            c0, c1, sheep[k], herder_speed, sheep_speed, report=verify_cage_reference(c0, sheep[k])
        )
        if not move.safe:
            problems.append(f'step {k}: unsafe move ({move.reason})')
        report = verify_cage_reference(c1, sheep[k + 1])
        if not report.all_caged:
            problems.append(
                f'step {k + 1}: no cage ({next(s.reason for s in report.sheep if not s.caged)})'
            )
    if to_goal and not herding_map.contains_goal(sheep[-1]).all():
        problems.append('the path ends with sheep outside the goal')
    if (
        to_goal
        and goal_test == 'sheep_and_herders'
        and not herding_map.contains_goal(configurations[-1]).all()
    ):
        problems.append('the path ends with herders outside the goal')
    return problems
