"""
The planner's /diagnostics.

The mission (phase, reason, re-plans, planning attempts), the measured cage (margin, P_max) and the
motion capture (pose rate per subject, who is missing or out of the team).
"""

from __future__ import annotations

import math

from herding_common import diagnostics
from herding_common.phase import Phase, phase_name

POSE_RATE_WARN = (
    0.5  # a subject whose poses arrive at less than this share of the best rate is flagged
)


def planner_diagnostics(node):
    """One DiagnosticArray for the planner node ``node`` (a PlannerNode; its lock held)."""
    now = node._now()
    steady = node._steady_now()
    s = node.scheduler.state
    name = node.get_fully_qualified_name()
    failed = sorted(node.herder_names[i] for i in node.scheduler.failed)
    mission_level = diagnostics.OK
    if s.phase == Phase.HOLDING or failed:
        mission_level = diagnostics.WARN
    if s.finished and not s.success:
        mission_level = diagnostics.ERROR
    mission = diagnostics.status(
        f'{name}: mission',
        'herding_planner',
        mission_level,
        f'{phase_name(s.phase)}: {s.reason}',
        {
            'phase': phase_name(s.phase),
            'step': s.sequence,
            'path step': s.path_index,
            'path steps': s.path_length,
            're-plans': s.replans,
            'planning attempts': node.planning_attempts,
            'planning': node.planning.busy,
            'failed herders': ', '.join(failed) or 'none',
        },
    )
    last = node.scheduler.monitor_.last
    if last is None:
        cage = diagnostics.status(
            f'{name}: cage', 'herding_planner', diagnostics.WARN, 'not measured yet', {}
        )
    else:
        level = diagnostics.OK if last.all_caged else diagnostics.ERROR
        cage = diagnostics.status(
            f'{name}: cage',
            'herding_planner',
            level,
            'every sheep caged' if last.all_caged else 'a sheep is not caged',
            {
                'min margin [m]': float(last.min_margin)
                if math.isfinite(last.min_margin)
                else -1.0,
                'P_max': float(last.p_max),
            },
        )
    rates = node.pose_rates.rates(steady)
    best = max(rates.values(), default=0.0)
    missing = node._measured(now)[2]
    slow = [n for n, r in rates.items() if best > 0 and r < POSE_RATE_WARN * best]
    level = diagnostics.ERROR if missing else diagnostics.WARN if slow else diagnostics.OK
    message = (
        f'no fresh pose of {", ".join(missing)}'
        if missing
        else f'slow pose streams: {", ".join(slow)}'
        if slow
        else 'every subject seen'
    )
    poses = diagnostics.status(
        f'{name}: motion capture',
        'herding_planner',
        level,
        message,
        {f'{n} [Hz]': r for n, r in rates.items()},
    )
    return diagnostics.array(node.get_clock().now().to_msg(), [mission, cage, poses])
