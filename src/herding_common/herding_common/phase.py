"""
The mission phases, one enum for every node: herding_msgs/Phase's constants.

Pure Python so that the ROS-free modules (the phase scheduler, the sheep models) can
use it; ``test_phase.py`` ties every member to the message's constant of that name.
"""

from __future__ import annotations

import enum


class Phase(enum.IntEnum):
    IDLE = 0  # no mission; herders hold position
    ACQUIRING = 1  # herders drive to the initial cage (paper section 6)
    HERDING = 2  # herders move to the step's waypoints; sheep move at bounded speed
    REPULSION = 3  # herders hold still; sheep are repelled
    HOLDING = 4  # the planner holds the cage (re-planning, fault); herders hold still
    DONE = 5  # every sheep is in the goal region; herders hold position


# Phases in which herders drive to waypoints; in every other phase they hold still.
MOVING_PHASES = frozenset({Phase.ACQUIRING, Phase.HERDING})


def phase_name(value: int) -> str:
    """Return the phase's name, or 'UNKNOWN(n)' for a number no phase has."""
    try:
        return Phase(value).name
    except ValueError:
        return f'UNKNOWN({value})'
