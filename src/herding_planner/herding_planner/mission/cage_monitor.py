"""
The live cage monitor: verifies the cage with *measured* positions, and keeps score.

The planner node calls :meth:`CageMonitor.check` at a fixed rate and at every phase
boundary. It remembers the smallest cage margin and the largest P_max (the paper's
metric: the largest potential any sheep sees, section 10) of the mission, and counts
*escapes*: instants at which a sheep that was caged is found outside every cage.
Metres, seconds.
"""

from __future__ import annotations

import math

from herding_planner.caging.cage_verification import CageReport, verify_cage
from herding_planner.caging.potential import DEFAULT_POTENTIAL, DistancePotential
import numpy as np


class CageMonitor:
    """Verify the measured cage and keep the mission's score."""

    def __init__(self, potential: DistancePotential = DEFAULT_POTENTIAL):
        self.potential = potential
        self.reset()

    def reset(self) -> None:
        self.min_margin = math.inf
        self.max_p = 0.0
        self.escapes = 0
        self.last: CageReport | None = None
        self._caged: np.ndarray | None = None

    def check(self, herders, sheep) -> CageReport:
        report = verify_cage(herders, sheep, self.potential)
        caged = np.array([s.caged for s in report.sheep], dtype=bool)
        if self._caged is not None and len(self._caged) == len(caged):
            self.escapes += int(np.count_nonzero(self._caged & ~caged))
        self._caged = caged
        if report.all_caged:
            self.min_margin = min(self.min_margin, report.min_margin)
        self.max_p = max(self.max_p, report.p_max)
        self.last = report
        return report


def reindexed(report: CageReport, herders: list[int]) -> CageReport:
    """``report`` of a subset of the herders, its chains in the indices of all of them."""
    if herders == list(range(len(herders))):
        return report

    def full(cage):
        segment = cage.weakest_segment
        return cage._replace(
            chain=tuple(herders[i] for i in cage.chain),
            weakest_segment=None if segment is None else tuple(herders[i] for i in segment),
        )

    return report.with_sheep(tuple(full(c) for c in report.sheep))
