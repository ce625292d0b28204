"""
Escapes, checked from a mission log with the caging core alone (no ROS).

Independent of what the planner claims: every logged pose record is verified with
verify_cage_reference (gudhi, not the planner's compiled kernel), on the ground truth
where the log has it (a simulation), else on the measured poses. From the first
instant at which every sheep is caged (the cage is acquired) until the end, a sheep
found outside every cage is an *escape* instant. The count is of such instants per
sheep, and of sheep that ever escaped.
"""

from __future__ import annotations

from dataclasses import dataclass

from herding_bringup.mission_log import MissionLog
from herding_planner.caging.cage_verification import verify_cage_reference
import numpy as np


@dataclass(frozen=True)
class EscapeCheck:
    records_checked: int
    caged_from: float | None  # first time every sheep was caged [s]
    escape_instants: int  # pose records with a sheep outside every cage
    escaped_sheep: tuple[str, ...]
    first_escape: float | None  # [s]
    min_margin: float  # smallest margin after acquisition [m]
    max_p: float  # largest P_max after acquisition
    judged_on: str = 'ground truth'  # or "measured poses" (a log without the truth)

    @property
    def escapes(self) -> int:
        return len(self.escaped_sheep)


def check_escapes(log: MissionLog) -> EscapeCheck:
    names = log.meta['sheep']
    caged_from = None
    instants, escaped, first = 0, set(), None
    min_margin, max_p, checked = np.inf, 0.0, 0
    for t, herders, sheep in zip(log.times, *log.judged_positions()):
        if np.isnan(herders).any() or np.isnan(sheep).any():
            continue
        report = verify_cage_reference(herders, sheep)
        checked += 1
        if caged_from is None:
            if not report.all_caged:
                continue
            caged_from = float(t)
        lost = [names[i] for i, s in enumerate(report.sheep) if not s.caged]
        if lost:
            instants += 1
            escaped.update(lost)
            first = float(t) if first is None else first
        else:
            min_margin = min(min_margin, report.min_margin)
        max_p = max(max_p, report.p_max)
    return EscapeCheck(
        checked,
        caged_from,
        instants,
        tuple(sorted(escaped)),
        first,
        float(min_margin),
        float(max_p),
        'ground truth' if log.has_truth else 'measured poses',
    )
