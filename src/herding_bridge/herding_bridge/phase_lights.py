"""
The LED colour a herder shows for the mission phase, as (r, g, b) in [0, 1].

The paper's robots show their phase on an LED.
"""

from __future__ import annotations

from herding_common.phase import Phase

PHASE_COLOURS = {
    Phase.IDLE: (0.3, 0.3, 0.3),  # grey
    Phase.ACQUIRING: (0.0, 0.4, 1.0),  # blue
    Phase.HERDING: (0.0, 1.0, 0.0),  # green
    Phase.REPULSION: (1.0, 0.0, 0.0),  # red
    Phase.HOLDING: (1.0, 0.6, 0.0),  # amber
    Phase.DONE: (1.0, 1.0, 1.0),  # white
}
FAULT_COLOUR = (
    1.0,
    0.0,
    1.0,
)  # magenta: the watchdog (or an operator stop) has stopped this herder


def phase_colour(phase: int, fault: bool = False) -> tuple[float, float, float]:
    if fault:
        return FAULT_COLOUR
    return PHASE_COLOURS.get(phase, FAULT_COLOUR)
