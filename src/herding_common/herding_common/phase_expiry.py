"""
A HERDING phase lasts its commanded duration, not until the planner says otherwise.

Proposition 2 bounds how far a sheep can wander in a HERDING phase of duration T, and
the planner ends the phase after T. If the planner is late (its process stalled, the
link is slow), the herders must not go on herding: from T + ``grace`` after the phase
arrived they act as in REPULSION (hold still, show the repulsion colour), and so does the
simulated flock, until the next phase comes. ``grace`` (0.1 s) covers the planner's
normal lateness (a control tick and the link) and stays well inside the 2 cm step slack
at v_s = 0.08 m/s. A duration of 0 means "until the next phase". Times are seconds on
the node's clock (simulated time under ``use_sim_time``). No ROS.
"""

from __future__ import annotations

import math

from herding_common.phase import Phase

GRACE = 0.1  # [s]


class PhaseExpiry:
    """Track the phase flag and when its HERDING phase has run out."""

    def __init__(self, grace: float = GRACE):
        self.grace = grace
        self.step: int | None = None
        self._phase: int | None = None
        self._until = math.inf

    def update(self, phase: int, step: int, duration: float, now: float) -> None:
        """
        Take a phase flag that arrived.

        The planner re-sends the current one, so only a new step starts the clock.
        """
        if step != self.step or phase != self._phase:
            self.step, self._phase = step, phase
            timed = phase == Phase.HERDING and math.isfinite(duration) and duration > 0
            self._until = now + duration + self.grace if timed else math.inf

    def expired(self, now: float) -> bool:
        return self._phase == Phase.HERDING and now > self._until

    def phase(self, now: float) -> int | None:
        """Return the phase to act on at ``now``: REPULSION once a HERDING phase has run out."""
        return Phase.REPULSION if self.expired(now) else self._phase
