"""The mission recorder: a node in the demo's process that writes the mission log
(mission_log.py): every subject's last valid pose at 10 Hz, every phase, the waypoints, the
cage status and faults. It also keeps what the demo's progress lines show.

The log keeps each subject's last pose that passes the planner's own validity rules (no
NaN, no occlusion at the origin, no unconfirmed jump), so that a mocap glitch is not
mistaken for an escape. Times are the node's clock (simulated under use_sim_time).
"""
from __future__ import annotations

from geometry_msgs.msg import PoseStamped
from herding_msgs.msg import CageStatus, Phase, TeamWaypoints
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from herding_bringup.mission_log import MissionLogWriter, finite_or_none
from herding_common.phase import Phase as PhaseEnum
from herding_common.phase import phase_name
from herding_common.qos import NO_EVENTS_SUB, POSE_QOS
from herding_common.subject_poses import SubjectPoses

RECORD_PERIOD = 0.1   # [s] between pose records
# The planner's QoS, with a deep reader queue: phase changes come in bursts (a failure,
# then re-forming) and the log must have every one of them.
RECORDER_PLAN_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                               durability=DurabilityPolicy.TRANSIENT_LOCAL)


class MissionRecorder:
    def __init__(self, node, writer: MissionLogWriter, herder_names: list[str], sheep_names: list[str]):
        self.node, self.writer = node, writer
        self.herder_names, self.sheep_names = list(herder_names), list(sheep_names)
        self.names = self.herder_names + self.sheep_names
        self.latest: dict[str, list] = {}
        self.phase = int(PhaseEnum.IDLE)
        self.step: int | None = None
        self.reason = ""
        self.feedback = None
        self.cage: CageStatus | None = None
        self._valid = SubjectPoses(self.names, timeout=1.0)
        for name in self.names:
            node.create_subscription(PoseStamped, f"/vicon/{name}/{name}", lambda m, n=name: self._on_pose(n, m),
                                     POSE_QOS, **NO_EVENTS_SUB)
        node.create_subscription(Phase, "/herding/phase", self._on_phase, RECORDER_PLAN_QOS)
        node.create_subscription(TeamWaypoints, "/herding/waypoints", self._on_waypoints, RECORDER_PLAN_QOS)
        node.create_subscription(CageStatus, "/herding/cage_status", self._on_cage, 10)
        node.create_timer(RECORD_PERIOD, self.record)

    def now(self) -> float:
        return self.node.get_clock().now().nanoseconds * 1e-9

    def every_subject_seen(self) -> bool:
        return len(self.latest) == len(self.names)

    def unseen(self) -> list[str]:
        return sorted(set(self.names) - set(self.latest))

    def _on_pose(self, name: str, msg) -> None:
        self._valid.offer_msg(name, msg)
        kept = self._valid.last_kept(name)
        if kept is not None:
            self.latest[name] = list(kept)

    def _on_phase(self, msg) -> None:
        if msg.step != self.step:
            self.step, self.phase, self.reason = msg.step, msg.phase, msg.reason
            self.writer.write({"type": "phase", "t": self.now(), "phase": msg.phase, "name": phase_name(msg.phase),
                               "step": msg.step, "duration": msg.duration, "reason": msg.reason})

    def _on_waypoints(self, msg) -> None:
        self.writer.write({"type": "waypoints", "t": self.now(), "step": msg.step,
                           "targets": [[p.x, p.y] for p in msg.targets]})

    def _on_cage(self, msg) -> None:
        self.writer.write({"type": "cage", "t": self.now(), "all_caged": msg.all_caged,
                           "min_margin": finite_or_none(msg.min_margin), "p_max": finite_or_none(msg.p_max),
                           "sheep": [{"name": s.sheep_name, "caged": s.caged, "chain": list(s.chain),
                                      "margin": finite_or_none(s.margin)} for s in msg.sheep]})
        self.cage = msg

    def record(self) -> None:
        self.writer.write({"type": "poses", "t": self.now(), "herders": [self.latest.get(n) for n in self.herder_names],
                           "sheep": [self.latest.get(n) for n in self.sheep_names]})

    def fault(self, subject: str, what: str) -> None:
        self.writer.write({"type": "fault", "t": self.now(), "subject": subject, "what": what})

    def progress_line(self, t: float) -> str:
        fb = self.feedback
        progress = f"step {fb.step}/{fb.total_steps}" if fb else ""
        margin = f"margin {self.cage.min_margin:.3f} m, P_max {self.cage.p_max:.3f}" if self.cage else ""
        return f"[t={t:6.1f} s] {phase_name(self.phase):<9} {progress:<14} {margin}  {self.reason}"
