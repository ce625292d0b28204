"""
Widening moves (caging/widening.py).

They raise a cage's margin for the sheep where they are, keep every herder within the step, leave
fixed herders and the map alone; and the mission's widening phases (mission/margin_recovery.py)
with a wear floor gain more than the flock can take back.
"""

from herding_planner.caging.cage_verification import verify_cage
from herding_planner.caging.widening import caged_margin, widening_move
from herding_planner.mission.margin_recovery import next_widening
from herding_planner.mission.mission_state import MissionConfig
from herding_planner.planning.team_motion import motion_is_free
from herding_planner.planning.workspace import Workspace
import numpy as np
import pytest
from shapely.geometry import box

OPEN = Workspace.rectangle(0.0, 0.0, 3.0, 3.0)
SHEEP = np.array([[1.5, 1.5]])


def _ring(n=6, radius=0.6, offset=(0.26, 0.0)):
    a = 2 * np.pi * np.arange(n) / n
    return SHEEP[0] + np.asarray(offset) + radius * np.c_[np.cos(a), np.sin(a)]


def test_a_move_widens_an_off_centre_cage_within_the_step():
    herders = _ring()
    start = verify_cage(herders, SHEEP).min_margin
    move = widening_move(herders, SHEEP, 0.01, OPEN)
    assert move is not None and move.gain >= 1e-3
    assert np.hypot(*(move.configuration - herders).T).max() <= 0.01 + 1e-12
    assert move.margin == pytest.approx(caged_margin(move.configuration, SHEEP))
    assert move.margin == pytest.approx(start + move.gain)


def test_repeated_moves_climb_well_past_the_start():
    herders = _ring()
    margins = [caged_margin(herders, SHEEP)]
    for _ in range(10):  # (in open space the ring would grow until it meets the walls)
        move = widening_move(herders, SHEEP, 0.4 * (margins[-1] - 0.01), OPEN)
        assert move is not None
        herders = move.configuration
        margins.append(move.margin)
    assert np.all(np.diff(margins) > 0) and margins[-1] > 3 * margins[0]


def test_fixed_herders_keep_their_places():
    herders = _ring()
    movable = np.array([True, False, True, True, False, True])
    move = widening_move(herders, SHEEP, 0.01, OPEN, movable=movable)
    assert move is not None
    assert np.array_equal(move.configuration[~movable], herders[~movable])
    assert widening_move(herders, SHEEP, 0.01, OPEN, movable=np.zeros(6, dtype=bool)) is None


def test_a_herder_the_map_blocks_stays_and_the_others_still_widen():
    herders = _ring()
    free = widening_move(herders, SHEEP, 0.02, OPEN)
    moves = free.configuration - herders
    most = int(np.argmax(np.hypot(*moves.T)))
    # A post just beyond the robot radius, in the way of the herder that moved most.
    ahead = herders[most] + moves[most] / np.linalg.norm(moves[most]) * 0.15
    walled = Workspace(OPEN.bounds, (box(*(ahead - 0.015), *(ahead + 0.015)),), OPEN.robot_radius)
    assert walled.points_free(herders).all()
    assert not walled.lines_free(herders[[most]], free.configuration[[most]]).all()
    move = widening_move(herders, SHEEP, 0.02, walled)
    assert move is not None and move.gain >= 1e-3
    assert motion_is_free(walled, herders, move.configuration)
    assert np.linalg.norm(move.configuration[most] - herders[most]) < np.linalg.norm(moves[most])


def test_no_move_for_a_flock_that_is_not_caged():
    herders = _ring(offset=(0.5, 0.0))  # the sheep is outside the ring
    assert not verify_cage(herders, SHEEP).all_caged
    assert widening_move(herders, SHEEP, 0.01, OPEN) is None


def test_with_a_wear_floor_a_widening_phase_gains_more_than_a_flock_running_for_the_gap_takes():
    # While the herders move the sheep may run at v_s anywhere (an escaping flock runs for
    # the weakest gap): with a wear floor above the cage's margin, the move's margin, less
    # what the sheep cover in its whole phase, must still beat the margin it started from.
    config = MissionConfig(wear_floor=0.1)
    moves = 0
    for offset in np.linspace(0.24, 0.275, 8):  # margins 0.06 .. 0.025 m
        for sheep_age in (0.0, 0.02, 0.05):
            herders = _ring(offset=(offset, 0.0))
            report = verify_cage(herders, SHEEP)
            action = next_widening(
                herders, SHEEP, report, config, sheep_age, OPEN, np.ones(6, dtype=bool)
            )
            if action.kind != 'move':
                continue
            moves += 1
            worst = caged_margin(action.configuration, SHEEP) - config.sheep_speed * (
                sheep_age + action.duration
            )
            assert worst >= report.min_margin - 1e-12, (offset, sheep_age)
    assert moves >= 12
