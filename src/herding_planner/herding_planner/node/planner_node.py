"""
Planner node.

Cage acquisition, the RRT caging planner, the phase scheduler and the live cage monitor, over DDS.
The logic is in herding_planner.mission (phase_scheduler.py, herder_watch.py, mission_record.py);
this is the shell.

Names are relative to the node's namespace (herding_common/topics.py):

subscribes  vicon/<name>/<name>     geometry_msgs/PoseStamped of every herder and sheep
                                    (sensor-data QoS; ``pose_topic``)
            <herder>/bridge_status  herding_msgs/BridgeStatus from each herder's bridge: its
                                    sign of life; silent for ``bridge_timeout`` (wall time)
                                    -> herder failed (so is a herder without a pose for
                                    ``herder_lost_timeout``)
publishes   herding/phase           herding_msgs/Phase, on every change and at ``heartbeat_rate``
                                    (bridges stop when it goes stale); reliable, transient local
            herding/waypoints       herding_msgs/TeamWaypoints for ACQUIRING and HERDING phases
            herding/cage_status     herding_msgs/CageStatus at ``monitor_rate``: the measured
                                    cage, P_max
            herding/markers         visualization_msgs/MarkerArray for RViz (frame ``frame_id``)
            /diagnostics            diagnostic_msgs/DiagnosticArray at 1 Hz: mission, cage,
                                    pose rates
serves      herding/herd            herding_msgs/action/Herd: a mission to a goal region
            herding/declare_herder_failed  herding_msgs/srv/DeclareHerderFailed

With ``autostart`` the mission to the map's (or ``goal_region``'s) goal starts once every
subject has been seen. With ``mission_record`` (a file) a planner restarted mid-mission
resumes the mission it was running, the action's goal region included (mission_record.py).
Run with ``use_sim_time: true`` against the simulated world.
"""

from __future__ import annotations

import re
import sys
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from herding_common import topics
from herding_common.diagnostics import PERIOD as DIAGNOSTICS_PERIOD
from herding_common.diagnostics import RateCounter
from herding_common.node_runner import run_node, spin_in_executor_loop
from herding_common.phase import MOVING_PHASES, phase_name
from herding_common.qos import NO_EVENTS_PUB, NO_EVENTS_SUB, PLAN_QOS
from herding_common.subject_poses import SubjectPoses
from herding_msgs.msg import BridgeStatus, CageStatus, Phase, TeamWaypoints
from herding_msgs.srv import DeclareHerderFailed
from herding_planner.jit import warm_up_kernels
from herding_planner.mission.bridge_watch import BridgeWatch
from herding_planner.mission.herder_watch import HerderWatch
from herding_planner.mission.mission_record import MissionRecord, RecordedMission, RecordKeeper
from herding_planner.mission.phase_scheduler import MissionScheduler
from herding_planner.node.herd_action import HerdAction
from herding_planner.node.planner_diagnostics import planner_diagnostics
from herding_planner.node.planner_messages import cage_markers, cage_status, team_waypoints
from herding_planner.node.planner_params import NODE_NAME, PlannerParams
from herding_planner.planning.background_planning import BackgroundPlanner
from herding_planner.planning.maps import with_goal
from herding_planner.planning.planning_log import PlanningAttempt, PlanningLogWriter
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from std_msgs.msg import Header
from visualization_msgs.msg import MarkerArray

SILENCE_CONFIRM = (
    0.5  # [s] a bridge's silence must last this much beyond bridge_timeout (bridge_watch.py)
)


class PlannerNode(Node):
    """The planner node: the shell around the mission scheduler."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        p = PlannerParams.from_node(self)
        self.params = p
        self.herder_names, self.sheep_names = list(p.herder_names), list(p.sheep_names)
        names = self.herder_names + self.sheep_names
        self.bridge_timeout = float(p.bridge_timeout)
        self.herder_lost_timeout = float(p.herder_lost_timeout)
        self.map = p.herding_map()
        self.mission_config = p.mission_config()
        diameter = self.map.workspace.diameter
        if p.safety_margin >= diameter:
            raise ValueError(
                f'safety_margin {p.safety_margin} m is larger than the map ({diameter:.2f} m)'
            )
        self.planning_time_limit = p.planning_time_limit
        self.autostart = bool(p.autostart)
        self.record = RecordKeeper(
            MissionRecord(p.mission_record, p.mission_record_max_age),
            self.get_logger().error,
            self.get_logger().warning,
        )
        self._resume = self.record.resumable(self.map, with_goal)
        self.scheduler = MissionScheduler(self.map, len(self.herder_names), self.mission_config)
        # A herder is told to hold while one is unseen, so a jump of its pose is never taken
        # for motion (subject_poses.py): a glitch is not a lost cage.
        self.poses = SubjectPoses(
            names,
            p.pose_timeout,
            self.map.workspace.extent,
            frame_id=p.frame_id,
            robots=self.herder_names,
            robot_max_speed=p.max_plausible_speed,
        )
        self.lock = threading.RLock()
        self._shutting_down = False
        # Compiled (once per machine) or loaded before any planning process starts.
        self.get_logger().info(f'planning kernels ready in {warm_up_kernels():.1f} s')
        self.planning = BackgroundPlanner()
        self.planning_log = PlanningLogWriter(p.planning_log, self.get_logger().error)
        self._published_sequence = -1
        # On the node's clock; None while it has no time yet (use_sim_time before the first
        # /clock reads 0), so that a mission begun then does not look seconds old at once.
        self._mission_started_at: float | None = None
        self._reported_finish = False
        self._events_logged = 0
        self._last_problem: dict[str, str] = {}  # per subject: the kind of its last pose problem
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        watch = (
            BridgeWatch(self.bridge_timeout, SILENCE_CONFIRM) if self.bridge_timeout > 0 else None
        )
        self.herder_watch = HerderWatch(self.herder_names, watch, self.herder_lost_timeout)
        self.pose_rates = RateCounter(names, self._steady_now())
        self.planning_attempts = 0

        # One thread runs every callback (the EventsExecutor of node_runner.py: the Python
        # executors' own overhead for eight 100 Hz pose streams was most of a core). Each
        # callback is short: planning runs in a process of its own, the action waits as a
        # coroutine, and a control tick takes milliseconds.
        for name in names:
            self.create_subscription(
                PoseStamped,
                topics.mocap_pose(name, p.pose_topic),
                lambda m, n=name: self._on_pose(n, m),
                qos_profile_sensor_data,
                **NO_EVENTS_SUB,
            )
        if self.bridge_timeout > 0:
            for name in self.herder_names:
                self.create_subscription(
                    BridgeStatus,
                    topics.bridge_status(name),
                    lambda _m, n=name: self._on_bridge(n),
                    10,
                    **NO_EVENTS_SUB,
                )
        self.create_service(
            DeclareHerderFailed,
            topics.DECLARE_HERDER_FAILED,
            self._on_declare_failed,
        )
        self.phase_pub = self.create_publisher(Phase, topics.PHASE, PLAN_QOS)
        self.waypoint_pub = self.create_publisher(TeamWaypoints, topics.WAYPOINTS, PLAN_QOS)
        self.status_pub = self.create_publisher(
            CageStatus, topics.CAGE_STATUS, 10, **NO_EVENTS_PUB
        )
        self.marker_pub = self.create_publisher(MarkerArray, topics.MARKERS, 10, **NO_EVENTS_PUB)
        self.diagnostics_pub = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, 10)
        self.create_timer(DIAGNOSTICS_PERIOD, self._publish_diagnostics, clock=self.steady)
        self.create_timer(1.0 / p.control_rate, self._control_tick)
        self.create_timer(1.0 / p.monitor_rate, self._monitor_tick)
        # The phase flag is the bridges' sign of a live link: sent on wall time, so it keeps
        # coming however slowly simulated time runs.
        self.create_timer(1.0 / p.heartbeat_rate, self._publish_phase, clock=self.steady)
        self.herd_action = HerdAction(self)
        self.get_logger().info(
            f"map '{self.map.name}', herders {self.herder_names}, sheep {self.sheep_names}, "
            f'v_r {p.herder_speed} m/s, v_s {p.sheep_speed} m/s, '
            f't_R/t_H {p.repulsion_ratio}, autostart {self.autostart}'
        )

    # ------------------------------------------------------------------ time and poses

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_pose(self, name: str, msg: PoseStamped):
        self.pose_rates.count(name)
        problem = self.poses.offer_msg(name, msg)
        # Once per subject and kind of problem in a row, not once per pose (the numbers change).
        kind = re.sub(r'[-+0-9.e]+', '#', problem)
        if problem and kind != self._last_problem.get(name):
            self.get_logger().error(problem)
        self._last_problem[name] = kind

    def _measured(self, now):
        herders, missing_h = self.poses.positions(self.herder_names, now)
        sheep, missing_s = self.poses.positions(self.sheep_names, now)
        failed = {self.herder_names[i] for i in self.scheduler.failed}
        return herders, sheep, [n for n in missing_h if n not in failed] + missing_s

    # ------------------------------------------------------------------ failed herders

    def _mission_time(self, now: float) -> float:
        """
        Return the seconds of the running (or last) mission on the node's clock.

        Counted from the first tick of the mission at which the clock had a time.
        """
        return 0.0 if self._mission_started_at is None else now - self._mission_started_at

    def _steady_now(self) -> float:
        return self.steady.now().nanoseconds * 1e-9

    def _position_of(self, name: str):
        """Return the herder's measured position if it is fresh, else None."""
        position, missing = self.poses.positions([name], self._now())
        return None if missing else position[0]

    def _on_bridge(self, name: str):
        with self.lock:
            change = self.herder_watch.bridge_heard(
                name, self._steady_now(), self.scheduler.failed
            )
            if change is not None:
                self._apply(change, self._now())

    def _apply(self, change, now: float):
        """Take a herder out of the team (failed) or back (it rejoins at the next acquisition)."""
        name = self.herder_names[change.herder]
        if change.failed:
            self.get_logger().error(f'herder {name} failed: {change.reason}')
            self.scheduler.declare_failed(
                change.herder, now, f'{name}: {change.reason}', self._position_of(name)
            )
        else:
            self.get_logger().info(change.reason)
            self.scheduler.declare_recovered(change.herder, now)

    def _check_team(self, now: float):
        """Failed and recovered herders, by the rules of herder_watch.py."""
        for change in self.herder_watch.silent_bridges(self._steady_now(), self.scheduler.failed):
            self._apply(change, now)
        ages = {name: self.poses.age(name, now) for name in self.poses.names}
        for change in self.herder_watch.lost_herders(
            ages,
            self.poses.timeout,
            self._mission_time(now),
            self.scheduler.failed,
            self.scheduler.active,
        ):
            self._apply(change, now)

    def _on_declare_failed(self, request, response):
        with self.lock:
            if request.herder_name not in self.herder_names:
                response.accepted = False
                response.message = (
                    f'unknown herder {request.herder_name!r}; herders are {self.herder_names}'
                )
                self.get_logger().error(f'declare_herder_failed refused: {response.message}')
                return response
            i = self.herder_names.index(request.herder_name)
            if i in self.scheduler.failed:
                response.accepted, response.message = (
                    True,
                    f'{request.herder_name} was already out of the team',
                )
                return response
            why = request.reason or 'declared failed'
            self.get_logger().error(f'herder {request.herder_name} declared failed: {why}')
            self.scheduler.declare_failed(
                i,
                self._now(),
                f'{request.herder_name}: {why}',
                self._position_of(request.herder_name),
            )
            self._log_events()
            left = len(self.scheduler.available)
            response.accepted = True
            response.message = f'{request.herder_name} is out of the team; {left} herders left' + (
                '' if left >= 3 else ': too few for a cage, holding'
            )
            return response

    # ------------------------------------------------------------------ the scheduler

    def _control_tick(self):
        with self.lock:
            now = self._now()
            if self._mission_started_at is None and self.scheduler.active and now > 0:
                self._mission_started_at = now
            self._check_team(now)
            herders, sheep, missing = self._measured(now)
            if not self.scheduler.active and not self.scheduler.state.finished and not missing:
                if self._resume is not None:
                    herding_map, mission = self._resume
                    self._resume, self.autostart = None, False
                    self.planning_time_limit = mission.planning_time_limit
                    self._begin(now, herding_map, begun=mission.begun)
                elif self.autostart:
                    self.autostart = False
                    self._begin(now)
            if self.scheduler.active:
                self.record.running(self._steady_now())
            if missing:
                self.scheduler.hold_for_poses(now, f'no fresh pose of {", ".join(missing)}')
            else:
                result = self.planning.result()
                if result is not None:
                    self.get_logger().info(
                        f'planning: {"found" if result.success else "failed"} '
                        f'({result.reason or f"{result.steps} steps"}) '
                        f'in {result.planning_time:.2f} s'
                    )
                    self.planning_log.returned(result)
                    self.scheduler.accept_plan(result, now)
                sheep_age = max(self.poses.age(name, now) for name in self.sheep_names)
                self.scheduler.update(now, herders, sheep, sheep_age)
                request = self.scheduler.take_plan_request()
                if request is not None:
                    self._start_planning(*request)
            if self.planning.busy and not self.scheduler.awaiting_plan:
                self.planning.stop()  # the mission moved on (a failure, a stop): no use for it
            if self.scheduler.state.sequence != self._published_sequence:
                self._publish_phase()
            self._log_events()
            self._report_finish(now)

    def _log_events(self):
        events = self.scheduler.state.events
        for event in events[self._events_logged:]:
            self.get_logger().info(str(event))
        self._events_logged = len(events)

    def _begin(self, now, herding_map=None, begun=None):
        self.planning.stop()
        self.scheduler.start(herding_map)
        goal = [
            [float(x), float(y)] for x, y in list(self.scheduler.map.goal.exterior.coords)[:-1]
        ]
        mission = RecordedMission(
            self.map.name,
            goal,
            float(self.planning_time_limit),
            time.time() if begun is None else begun,
        )
        self.record.begun(mission, self._steady_now())
        self._events_logged = 0
        self._mission_started_at = now if now > 0 else None
        self._reported_finish = False
        self.get_logger().info(
            f'mission to the goal {list(self.scheduler.map.goal.exterior.coords)[:4]} started'
        )

    def _start_planning(self, herders, sheep, fixed):
        # Each attempt its own seed, the first `seed`.
        config = self.params.planner_config(
            self.scheduler.state.plans_requested - 1,
            self.scheduler.plan_slack,
            self.planning_time_limit,
        )
        attempt = PlanningAttempt(
            self.scheduler.planning_map,
            config,
            herders,
            sheep,
            fixed,
            self.scheduler.state.phase_start,
        )
        self.planning.start(attempt)
        self.planning_log.started(attempt)
        self.planning_attempts += 1

    def request_stop(self):
        """Abort a running action's goal (node_runner.run_node calls this first)."""
        self._shutting_down = True
        self.herd_action.stop()

    def destroy_node(self):
        self.request_stop()
        self.planning.stop()
        if self.context.ok():
            # The bridges stop at once, not a plan_timeout later.
            with self.lock:
                self.scheduler.stop(self._now(), 'the planner shut down')
                self._log_events()
                self._publish_phase()
            self.phase_pub.wait_for_all_acked(Duration(seconds=0.5))
        super().destroy_node()

    def _report_finish(self, now):
        s = self.scheduler.state
        if s.finished and not self._reported_finish:
            self._reported_finish = True
            if not self._shutting_down:  # a stopped planner keeps it: see mission_record.py
                self.record.ended()
            m = self.scheduler.monitor_
            text = (
                f'{"SUCCESS" if s.success else "FAILED"}: {s.reason}; {s.steps} herding steps, '
                f'{s.replans} re-plans (and {s.horizon_replans} from the measured state), '
                f'smallest margin {m.min_margin:.3f} m, largest P_max {m.max_p:.3f}, '
                f'escapes {m.escapes}, mission time {self._mission_time(now):.1f} s'
            )
            (self.get_logger().info if s.success else self.get_logger().error)(text)

    # ------------------------------------------------------------------ outputs

    def _publish_phase(self):
        with self.lock:
            s = self.scheduler.state
            msg = Phase()
            msg.header.stamp = self.get_clock().now().to_msg()
            msg.header.frame_id = self.params.frame_id
            msg.phase, msg.step, msg.duration, msg.reason = (
                s.phase,
                s.sequence,
                float(s.phase_duration),
                s.reason,
            )
            if s.sequence != self._published_sequence:
                self._published_sequence = s.sequence
                if s.phase in MOVING_PHASES and s.targets is not None:
                    self.waypoint_pub.publish(
                        team_waypoints(
                            msg.header,
                            s.sequence,
                            self.herder_names,
                            s.targets,
                            s.herding_duration,
                            self.mission_config.herder_speed,
                        )
                    )
                self.get_logger().info(
                    f'[{s.sequence}] {phase_name(s.phase)} {s.phase_duration:.2f} s: {s.reason}'
                )
            self.phase_pub.publish(msg)

    def _monitor_tick(self):
        with self.lock:
            now = self._now()
            herders, sheep, missing = self._measured(now)
            if missing:
                return
            report = self.scheduler.monitor(herders, sheep)
            header = Header(stamp=self.get_clock().now().to_msg(), frame_id=self.params.frame_id)
            self.status_pub.publish(
                cage_status(
                    header,
                    self.scheduler.state.sequence,
                    report,
                    self.herder_names,
                    self.sheep_names,
                )
            )
            self.marker_pub.publish(
                cage_markers(
                    header,
                    self.map,
                    self.scheduler.map.goal,
                    self.scheduler.state.targets,
                    herders,
                    report,
                )
            )

    def _publish_diagnostics(self):
        with self.lock:
            self.diagnostics_pub.publish(planner_diagnostics(self))


def main(args=None):
    # Eight 100 Hz pose streams: the executor's own loop, not a spin_once per event.
    return run_node(PlannerNode, 'herding_planner', args, spin=spin_in_executor_loop)


if __name__ == '__main__':
    sys.exit(main())
