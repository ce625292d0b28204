"""The LED colour a herder shows for the mission phase (the paper's robots show their
phase on an LED), as (r, g, b) in [0, 1]. Phase numbers are herding_msgs/Phase's."""
from __future__ import annotations

IDLE, ACQUIRING, HERDING, REPULSION, HOLDING, DONE = range(6)

PHASE_COLOURS = {
    IDLE: (0.3, 0.3, 0.3),        # grey
    ACQUIRING: (0.0, 0.4, 1.0),   # blue
    HERDING: (0.0, 1.0, 0.0),     # green
    REPULSION: (1.0, 0.0, 0.0),   # red
    HOLDING: (1.0, 0.6, 0.0),     # amber
    DONE: (1.0, 1.0, 1.0),        # white
}
FAULT_COLOUR = (1.0, 0.0, 1.0)    # magenta: the watchdog has stopped this herder

MOVING_PHASES = (ACQUIRING, HERDING)


def phase_colour(phase: int, fault: bool = False) -> tuple[float, float, float]:
    if fault:
        return FAULT_COLOUR
    return PHASE_COLOURS.get(phase, FAULT_COLOUR)
