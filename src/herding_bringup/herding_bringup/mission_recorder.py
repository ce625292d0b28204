"""
The mission recorder.

A node in the demo's process that writes the mission log (mission_log.py): every simulation state
of the simulated world (the true positions beside the measured ones, 10 Hz of simulated time),
every phase, the waypoints, the cage status and faults. It also keeps what the demo's progress
lines show.

The world's state, not the 100 Hz pose streams, is what it reads: one message per record,
and the truth, so that a mocap glitch is neither mistaken for an escape nor hides one.
Times are the node's clock (simulated under use_sim_time).
"""

from __future__ import annotations

import math

from herding_bringup.mission_log import finite_or_none, MissionLogWriter
from herding_common import topics
from herding_common.phase import Phase as PhaseEnum
from herding_common.phase import phase_name
from herding_common.stamps import stamp_seconds
from herding_msgs.msg import CageStatus, Phase, SimulationState, TeamWaypoints
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

# The planner's QoS, with a deep reader queue: phase changes come in bursts (a failure,
# then re-forming) and the log must have every one of them.
RECORDER_PLAN_QOS = QoSProfile(
    depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)


class MissionRecorder:
    def __init__(
        self, node, writer: MissionLogWriter, herder_names: list[str], sheep_names: list[str]
    ):
        self.node, self.writer = node, writer
        self.herder_names, self.sheep_names = list(herder_names), list(sheep_names)
        self.names = self.herder_names + self.sheep_names
        self.state: SimulationState | None = None
        self.phase = int(PhaseEnum.IDLE)
        self.step: int | None = None
        self.reason = ''
        self.feedback = None
        self.cage: CageStatus | None = None
        node.create_subscription(SimulationState, topics.SIMULATION_STATE, self._on_state, 10)
        node.create_subscription(Phase, topics.PHASE, self._on_phase, RECORDER_PLAN_QOS)
        node.create_subscription(
            TeamWaypoints, topics.WAYPOINTS, self._on_waypoints, RECORDER_PLAN_QOS
        )
        node.create_subscription(CageStatus, topics.CAGE_STATUS, self._on_cage, 10)

    def now(self) -> float:
        return self.node.get_clock().now().nanoseconds * 1e-9

    def every_subject_seen(self) -> bool:
        """Return whether the world runs with every subject of the mission."""
        return not self.unseen()

    def unseen(self) -> list[str]:
        return sorted(set(self.names) - set(self.state.names if self.state is not None else ()))

    def _on_state(self, msg: SimulationState) -> None:
        self.state = msg
        if not self.unseen():
            self.record()

    def _on_phase(self, msg) -> None:
        if msg.step != self.step:
            self.step, self.phase, self.reason = msg.step, msg.phase, msg.reason
            self.writer.write(
                {
                    'type': 'phase',
                    't': self.now(),
                    'stamp': stamp_seconds(msg.header.stamp),  # the planner's decision
                    'phase': msg.phase,
                    'name': phase_name(msg.phase),
                    'step': msg.step,
                    'duration': msg.duration,
                    'reason': msg.reason,
                }
            )

    def _on_waypoints(self, msg) -> None:
        self.writer.write(
            {
                'type': 'waypoints',
                't': self.now(),
                'step': msg.step,
                'targets': [[p.x, p.y] for p in msg.targets],
            }
        )

    def _on_cage(self, msg) -> None:
        self.writer.write(
            {
                'type': 'cage',
                't': self.now(),
                'all_caged': msg.all_caged,
                'min_margin': finite_or_none(msg.min_margin),
                'p_max': finite_or_none(msg.p_max),
                'sheep': [
                    {
                        'name': s.sheep_name,
                        'caged': s.caged,
                        'chain': list(s.chain),
                        'margin': finite_or_none(s.margin),
                    }
                    for s in msg.sheep
                ],
            }
        )
        self.cage = msg

    def record(self) -> None:
        """Write the latest world state as a poses record; nothing before the first state."""
        msg = self.state
        if msg is None:
            return
        index = {name: i for i, name in enumerate(msg.names)}

        def rows(points, names):
            return [_xy(points[index[n]]) for n in names]

        self.writer.write(
            {
                'type': 'poses',
                't': stamp_seconds(msg.header.stamp),
                'herders': rows(msg.measured_positions, self.herder_names),
                'sheep': rows(msg.measured_positions, self.sheep_names),
                'true_herders': rows(msg.true_positions, self.herder_names),
                'true_sheep': rows(msg.true_positions, self.sheep_names),
            }
        )

    def fault(self, subject: str, what: str) -> None:
        self.writer.write({'type': 'fault', 't': self.now(), 'subject': subject, 'what': what})

    def progress_line(self, t: float) -> str:
        fb = self.feedback
        progress = f'step {fb.step}/{fb.total_steps}' if fb else ''
        margin = (
            f'margin {self.cage.min_margin:.3f} m, P_max {self.cage.p_max:.3f}'
            if self.cage
            else ''
        )
        return f'[t={t:6.1f} s] {phase_name(self.phase):<9} {progress:<14} {margin}  {self.reason}'


def _xy(point):
    """[x, y] of a point, None if it is not finite (JSON has no NaN)."""
    return [point.x, point.y] if math.isfinite(point.x) and math.isfinite(point.y) else None
