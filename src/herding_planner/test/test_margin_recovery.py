"""Margin recovery (mission/margin_recovery.py): the running system's widening phases, with
a wear floor, gain more than the flock can take back."""
import numpy as np

from herding_planner.caging.cage_verification import verify_cage
from herding_planner.caging.widening import caged_margin
from herding_planner.mission.margin_recovery import next_widening
from herding_planner.mission.mission_state import MissionConfig
from herding_planner.planning.workspace import Workspace

OPEN = Workspace.rectangle(0.0, 0.0, 3.0, 3.0)
SHEEP = np.array([[1.5, 1.5]])


def _ring(n=6, radius=0.6, offset=(0.26, 0.0)):
    a = 2 * np.pi * np.arange(n) / n
    return SHEEP[0] + np.asarray(offset) + radius * np.c_[np.cos(a), np.sin(a)]


def test_with_a_wear_floor_a_widening_phase_gains_more_than_a_flock_running_for_the_gap_can_take_back():
    # While the herders move the sheep may run at v_s anywhere (an escaping flock runs for
    # the weakest gap): with a wear floor above the cage's margin, the move's margin, less
    # what the sheep cover in its whole phase, must still beat the margin it started from.
    config = MissionConfig(wear_floor=0.1)
    moves = 0
    for offset in np.linspace(0.24, 0.275, 8):          # margins 0.06 .. 0.025 m
        for sheep_age in (0.0, 0.02, 0.05):
            herders = _ring(offset=(offset, 0.0))
            report = verify_cage(herders, SHEEP)
            action = next_widening(herders, SHEEP, report, config, sheep_age, OPEN, np.ones(6, dtype=bool))
            if action.kind != "move":
                continue
            moves += 1
            worst = caged_margin(action.configuration, SHEEP) - config.sheep_speed * (sheep_age + action.duration)
            assert worst >= report.min_margin - 1e-12, (offset, sheep_age)
    assert moves >= 12
