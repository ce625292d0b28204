"""
Mocap bridge node: VICON-style poses + the planner's waypoints -> herder velocity commands.

One instance per herder (``robot_names: [herder_0]``, node name ``mocap_bridge_herder_0``,
in the system's namespace like every other node) or one for the whole team. Per robot ``r``:

subscribes (names relative to the node's namespace, herding_common/topics.py)
  vicon/<r>/<r>             geometry_msgs/PoseStamped in ``frame_id`` (world), sensor-data QoS
                            (``pose_topic``)
  herding/phase             herding_msgs/Phase (reliable, transient local)
  herding/waypoints         herding_msgs/TeamWaypoints (reliable, transient local)
  herding/operator_stop     std_msgs/Bool (reliable, transient local): true stops every wheel,
                            whatever the planner says, until false releases it
publishes
  <r>/cmd_vel               geometry_msgs/TwistStamped, body frame <r>/base_link
  <r>/wheel_speeds          herding_msgs/WheelSpeeds [rad/s], sign convention in omni_kinematics.py
  <r>/led                   std_msgs/ColorRGBA, the phase colour (magenta: stopped by the
                            watchdog or the operator)
  <r>/bridge_status         herding_msgs/BridgeStatus at ``status_rate`` (wall time) and on
                            changes: the planner's sign that this bridge is alive; the fault
  /diagnostics              diagnostic_msgs/DiagnosticArray at 1 Hz: per robot, the accepted pose
                            rate, driving or not, the watchdog's fault, the operator stop

In ACQUIRING and HERDING the robot drives to its waypoint of the current step; in every
other phase, and whenever the pose is invalid or stale or the plan is stale, it commands
zero. A command is computed on every accepted pose (lowest latency); a timer at
``control_rate`` on the steady clock enforces the watchdog when poses stop arriving.
Besides the stamps' age, the watchdog counts wall time since a pose and a phase flag
last *arrived* (``link_timeout``): a cut network link stops the robot even under
``use_sim_time``, when the node's own clock stops with /clock. Only rclpy, the message
packages and numpy are imported: the node runs on a herder's Raspberry Pi.
"""

from __future__ import annotations

import math
import re
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, TwistStamped
from herding_bridge.omni_kinematics import OmniBase
from herding_bridge.phase_lights import phase_colour
from herding_bridge.waypoint_control import WaypointController
from herding_common import diagnostics, topics
from herding_common.diagnostics import PERIOD as DIAGNOSTICS_PERIOD
from herding_common.diagnostics import RateCounter
from herding_common.frames import WORLD_FRAME
from herding_common.node_runner import run_node
from herding_common.parameters import declare_parameters, Param
from herding_common.phase import MOVING_PHASES
from herding_common.phase_expiry import PhaseExpiry
from herding_common.pose_watchdog import PoseWatchdog
from herding_common.qos import NO_EVENTS_PUB, NO_EVENTS_SUB, PLAN_QOS
from herding_common.stamps import stamp_seconds
from herding_msgs.msg import BridgeStatus, Phase, TeamWaypoints, WheelSpeeds
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from std_msgs.msg import Bool, ColorRGBA

_NUMBER = re.compile(r'\d+(\.\d+)?')


def fault_kind(fault: str) -> str:
    """
    Return a fault without its measured numbers.

    "pose is stale (0.12 s old)" and "(0.13 s old)" are one fault, logged once, not once per
    pose while the age ticks up.
    """
    return _NUMBER.sub('#', fault)


PARAMETERS = (
    Param('robot_names', [''], 'herders this bridge drives (motion-capture subject names)'),
    Param(
        'pose_topic',
        topics.MOCAP_POSE,
        "pose topic per robot, relative to the node's namespace unless it "
        'starts with /; {name} is replaced',
    ),
    Param(
        'frame_id',
        WORLD_FRAME,
        'frame the poses must be in (a pose in another frame stops the robot)',
    ),
    Param(
        'max_speed',
        0.2,
        "v_r: the largest translational speed [m/s]; the plan's safety assumes it",
        1e-3,
        10.0,
    ),
    Param(
        'gain',
        WaypointController.gain,
        'proportional gain of the waypoint controller [1/s]',
        1e-3,
        1000.0,
    ),
    Param(
        'position_tolerance',
        WaypointController.tolerance,
        'closer to the waypoint than this counts as arrived [m]',
        0.0,
        1.0,
    ),
    Param('heading', 0.0, 'yaw the herder holds [rad]', -math.pi, math.pi),
    Param('heading_gain', 2.0, 'proportional gain of the heading controller [1/s]', 1e-3, 1000.0),
    Param('max_yaw_rate', 1.0, 'largest yaw rate [rad/s]', 1e-3, 100.0),
    Param(
        'wheel_angles_deg',
        [90.0, 210.0, 330.0],
        'wheel mount angles from body x, counter-clockwise [deg]',
    ),
    Param('wheel_radius', 0.03, 'wheel radius [m]', 1e-4, 10.0),
    Param('base_radius', 0.10, "centre of the base to the wheels' contact points [m]", 1e-4, 10.0),
    Param(
        'max_wheel_speed',
        20.0,
        'wheel speed limit [rad/s]; all wheels are scaled together above it',
        1e-3,
        1e4,
    ),
    Param('pose_timeout', 0.1, 'a pose older than this stops the robot [s]', 1e-3, 10.0),
    Param('plan_timeout', 0.5, 'a phase flag older than this stops the robot [s]', 1e-3, 60.0),
    Param(
        'link_timeout',
        0.2,
        'no pose or no phase flag arriving for this long (wall time) stops the robot [s]',
        1e-3,
        60.0,
    ),
    Param(
        'max_plausible_speed',
        1.0,
        'a pose jumping faster than this is rejected [m/s]',
        1e-3,
        100.0,
    ),
    Param('control_rate', 50.0, 'watchdog rate [Hz]', 0.1, 10000.0),
    Param(
        'startup_hold',
        1.0,
        'after its first phase flag, the robot holds this long (wall time) so that latched '
        'state, above all an operator stop, arrives before it first drives [s]',
        0.0,
        60.0,
    ),
    Param(
        'status_rate',
        5.0,
        'bridge_status rate [Hz] (wall time); the planner counts a silent bridge as failed',
        0.1,
        1000.0,
    ),
)


class _Robot:
    """One driven robot: its watchdog, its publishers and the messages they reuse."""

    def __init__(self, name: str, watchdog: PoseWatchdog):
        self.name = name
        self.watchdog = watchdog
        self.stopped_because = 'starting'
        self.logged_fault = 'starting'  # fault_kind of the fault last logged
        self.received = -math.inf  # steady-clock time of the last accepted pose [s]
        self.driving = False
        self.cmd_pub = self.wheel_pub = self.led_pub = self.status_pub = None
        self.led_colour = None
        # One message of each kind per robot, refilled for every command: building a
        # message (its header, its stamp) cost more than publishing it.
        self.cmd = TwistStamped()
        self.cmd.header.frame_id = f'{name}/base_link'
        self.wheels = WheelSpeeds()
        self.wheels.header.frame_id = self.cmd.header.frame_id


class MocapBridge(Node):
    """The bridge node: poses and waypoints in, wheel commands out."""

    def __init__(self, node_name: str = 'mocap_bridge', **kwargs):
        super().__init__(node_name, **kwargs)
        p = self._declare_parameters()
        self.base = OmniBase(
            tuple(math.radians(a) for a in p['wheel_angles_deg']),
            p['wheel_radius'],
            p['base_radius'],
            p['max_wheel_speed'],
        )
        self.controller = WaypointController(
            p['gain'],
            p['max_speed'],
            p['position_tolerance'],
            p['heading'],
            p['heading_gain'],
            p['max_yaw_rate'],
        )
        self.plan_timeout = p['plan_timeout']
        self.frame_id = p['frame_id']
        self.link_timeout = p['link_timeout']
        self.startup_hold = p['startup_hold']
        self.drive_after: float | None = None  # steady time; set by the first phase flag
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.phase_received = -math.inf
        self.phase: Phase | None = None
        self.expiry = PhaseExpiry()
        self._expired_step_logged = None
        self.waypoints: TeamWaypoints | None = None
        self.robots: dict[str, _Robot] = {}
        for name in p['robot_names']:
            robot = _Robot(name, PoseWatchdog(p['pose_timeout'], p['max_plausible_speed']))
            robot.wheels.wheel_angles = list(self.base.wheel_angles)
            robot.cmd_pub = self.create_publisher(
                TwistStamped, topics.cmd_vel(name), 10, **NO_EVENTS_PUB
            )
            robot.wheel_pub = self.create_publisher(
                WheelSpeeds, topics.wheel_speeds(name), 10, **NO_EVENTS_PUB
            )
            robot.led_pub = self.create_publisher(
                ColorRGBA, topics.led(name), PLAN_QOS, **NO_EVENTS_PUB
            )
            robot.status_pub = self.create_publisher(
                BridgeStatus, topics.bridge_status(name), 10, **NO_EVENTS_PUB
            )
            self.create_subscription(
                PoseStamped,
                topics.mocap_pose(name, p['pose_topic']),
                lambda msg, r=robot: self._on_pose(r, msg),
                qos_profile_sensor_data,
                **NO_EVENTS_SUB,
            )
            self.robots[name] = robot
        self.operator_stop = False
        # The operator's stop does not depend on the planner: True on this latched topic stops
        # every bridge's wheels (and shows the fault colour) until False releases it.
        stop = self.create_subscription(
            Bool, topics.OPERATOR_STOP, self._on_operator_stop, PLAN_QOS
        )
        self.operator_stop_topic = stop.topic_name  # resolved, for the messages that name it
        self.operator_stop_fault = f'operator stop ({self.operator_stop_topic} is true)'
        self.startup_fault = (
            f'holding {p["startup_hold"]} s after the first phase flag '
            f'for latched state ({self.operator_stop_topic})'
        )
        self.create_subscription(Phase, topics.PHASE, self._on_phase, PLAN_QOS)
        self.create_subscription(TeamWaypoints, topics.WAYPOINTS, self._on_waypoints, PLAN_QOS)
        self.watchdog_period = 1.0 / p['control_rate']
        self.create_timer(self.watchdog_period, self._watchdog_tick, clock=self.steady)
        self.create_timer(1.0 / p['status_rate'], self._publish_status, clock=self.steady)
        self.pose_rates = RateCounter(self.robots, self._steady_now())
        self.diagnostics_pub = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, 10)
        self.create_timer(DIAGNOSTICS_PERIOD, self._publish_diagnostics, clock=self.steady)
        self.get_logger().info(
            f'bridging {", ".join(self.robots)}: wheels at {p["wheel_angles_deg"]} deg, '
            f'v_r {p["max_speed"]} m/s, pose timeout {p["pose_timeout"]} s'
        )

    def _declare_parameters(self) -> dict:
        values = declare_parameters(self, PARAMETERS)
        problems = []
        names = [n for n in values['robot_names'] if n]
        if not names:
            problems.append('robot_names is empty: name at least one herder')
        if len(set(names)) != len(names):
            problems.append(f'robot_names has duplicates: {names}')
        values['robot_names'] = names
        try:
            topics.check_pose_topic(values['pose_topic'])
        except ValueError as e:
            problems.append(str(e))
        if len(values['wheel_angles_deg']) != 3:
            problems.append(
                f'wheel_angles_deg needs three angles, got {list(values["wheel_angles_deg"])}'
            )
        if problems:
            raise ValueError('; '.join(problems))
        return values

    # ------------------------------------------------------------------ inputs

    @staticmethod
    def _steady_now() -> float:
        """
        Return the time [s] on CLOCK_MONOTONIC, the steady clock the timers run on.

        Read directly: rclpy's Clock.now() costs microseconds, and this runs several times per
        pose.
        """
        return time.monotonic()

    def _ros_now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_phase(self, msg: Phase):
        self.phase = msg
        self.phase_received = self._steady_now()
        if self.drive_after is None:
            self.drive_after = self.phase_received + self.startup_hold
        self.expiry.update(msg.phase, msg.step, msg.duration, self._ros_now())
        for robot in self.robots.values():
            self._show_phase(robot, always=True)

    def _on_operator_stop(self, msg: Bool):
        if bool(msg.data) == self.operator_stop:
            return
        self.operator_stop = bool(msg.data)
        if self.operator_stop:
            self.get_logger().warning(
                f'operator stop on {self.operator_stop_topic}: wheels to zero until released'
            )
        else:
            self.get_logger().info(f'operator stop released on {self.operator_stop_topic}')
        for robot in self.robots.values():
            self._command(robot)

    def _on_waypoints(self, msg: TeamWaypoints):
        if len(msg.herder_names) != len(msg.targets):
            self.get_logger().error(
                f'waypoints of step {msg.step} name {len(msg.herder_names)} herders '
                f'but give {len(msg.targets)} targets: ignored'
            )
            return
        self.waypoints = msg

    def _on_pose(self, robot: _Robot, msg: PoseStamped):
        if msg.header.frame_id != self.frame_id:
            self._stop(robot, f'pose is in frame {msg.header.frame_id!r}, not {self.frame_id!r}')
            return
        p, q = msg.pose.position, msg.pose.orientation
        problem = robot.watchdog.offer(
            p.x, p.y, p.z, q.x, q.y, q.z, q.w, stamp_seconds(msg.header.stamp)
        )
        if problem:
            self._stop(robot, problem)
            return
        robot.received = self._steady_now()
        self.pose_rates.count(robot.name)
        self._command(robot)

    def _watchdog_tick(self):
        now, steady = self._ros_now(), self._steady_now()
        for robot in self.robots.values():
            if steady - robot.received < self.watchdog_period:
                continue  # a pose arrived since the last tick, and commanded the robot
            if robot.watchdog.fresh_pose(now) is None:
                self._stop(robot, robot.watchdog.last_problem)
            else:
                self._command(robot)

    # ------------------------------------------------------------------ outputs

    def _command(self, robot: _Robot):
        now = self._ros_now()
        pose = robot.watchdog.fresh_pose(now)
        if pose is None:
            self._stop(robot, robot.watchdog.last_problem)
            return
        why = (
            (self.operator_stop_fault if self.operator_stop else None)
            or self._startup_problem()
            or self._link_problem(robot)
            or self._plan_problem(robot, now)
        )
        if why is None:
            target = self._target(robot)
            if target is None:
                why = f'no waypoint for {robot.name} in step {self.phase.step}'
        if why is not None:
            self._publish(robot, (0.0, 0.0, 0.0), why, now)
            return
        limit = self.waypoints.max_speed if self.waypoints.max_speed > 0 else None
        self._publish(
            robot, self.controller.body_twist((pose.x, pose.y), pose.yaw, target, limit), '', now
        )

    def _startup_problem(self) -> str | None:
        """
        Return the start-up hold's fault while it lasts.

        A latched operator stop may arrive after the first pose and phase flag (discovery
        takes seconds and has no order): hold ``startup_hold`` after the first phase flag.
        """
        if self.drive_after is None:
            return None  # before the first phase flag, _plan_problem stops the robot
        return self.startup_fault if self._steady_now() < self.drive_after else None

    def _link_problem(self, robot: _Robot) -> str | None:
        """Return a fault if poses or phase flags have stopped arriving (wall time)."""
        now = self._steady_now()
        if now - robot.received > self.link_timeout:
            return (
                f'no pose has arrived for {now - robot.received:.2f} s '
                f'(link_timeout {self.link_timeout} s)'
            )
        if self.phase is not None and now - self.phase_received > self.link_timeout:
            return (
                f'no phase flag has arrived for {now - self.phase_received:.2f} s '
                f'(link_timeout {self.link_timeout} s): link to the planner lost?'
            )
        return None

    def _plan_problem(self, robot: _Robot, now: float) -> str | None:
        """None when the robot should track its waypoint; '' to hold still; else a fault."""
        if self.phase is None:
            return 'no phase flag received yet'
        age = now - stamp_seconds(self.phase.header.stamp)
        if age > self.plan_timeout:
            return f'plan is stale (phase flag {age:.2f} s old, timeout {self.plan_timeout} s)'
        if self.phase.phase not in MOVING_PHASES:
            return ''
        if self.expiry.expired(now):
            # The planner is late to end this herding step: hold, as in REPULSION.
            if self._expired_step_logged != self.phase.step:
                self._expired_step_logged = self.phase.step
                self.get_logger().warning(
                    f'herding step {self.phase.step} has run its {self.phase.duration:.2f} s '
                    f'and no new phase has come: holding still (repulsion)'
                )
            return ''
        if self.waypoints is None or self.waypoints.step != self.phase.step:
            return f'no waypoints for step {self.phase.step} yet'
        return None

    def _target(self, robot: _Robot):
        for name, point in zip(self.waypoints.herder_names, self.waypoints.targets):
            if name == robot.name:
                if not (math.isfinite(point.x) and math.isfinite(point.y)):
                    return None
                return (point.x, point.y)
        return None

    def _stop(self, robot: _Robot, why: str):
        self._publish(robot, (0.0, 0.0, 0.0), why)

    def destroy_node(self):
        if self.context.ok():  # its last act: the wheels at zero
            self.stop_all('the bridge is shutting down')
        super().destroy_node()

    def stop_all(self, why: str, ack_timeout: float = 0.2):
        """
        Command zero to every robot's wheels, e.g. as the node's last act.

        Then wait, up to ``ack_timeout`` s, for the motor drivers to have it (reliable topics).
        """
        for robot in self.robots.values():
            self._stop(robot, why)
        for robot in self.robots.values():
            for publisher in (robot.wheel_pub, robot.cmd_pub):
                publisher.wait_for_all_acked(Duration(seconds=ack_timeout))

    def _publish(self, robot: _Robot, twist, fault: str, now: float | None = None):
        """
        Command ``twist`` (body frame), or zero with the ``fault`` that stops it.

        ``now`` [s, node clock] if the caller has read it already.
        """
        if fault != robot.stopped_because:
            kind = fault_kind(fault)
            if kind != robot.logged_fault:
                if fault:
                    self.get_logger().error(f'{robot.name}: stopping: {fault}')
                elif robot.logged_fault != 'starting':
                    self.get_logger().info(f'{robot.name}: moving again')
                robot.logged_fault = kind
            robot.stopped_because = fault
        self._show_phase(robot, now=now)
        vx, vy, wz = twist
        driving = any(v != 0.0 for v in twist)
        changed = driving != robot.driving
        robot.driving = driving
        wheels, scale = self.base.wheel_speeds(vx, vy, wz)
        vx, vy, wz = vx * scale, vy * scale, wz * scale
        cmd, out = robot.cmd, robot.wheels
        cmd.header.stamp = out.header.stamp = self.get_clock().now().to_msg()  # as it goes out
        cmd.twist.linear.x, cmd.twist.linear.y, cmd.twist.angular.z = (
            float(vx),
            float(vy),
            float(wz),
        )
        robot.cmd_pub.publish(cmd)
        out.speeds = [float(w) for w in wheels]
        robot.wheel_pub.publish(out)
        if changed:
            self._publish_status(robot)

    def _publish_status(self, robot: _Robot | None = None):
        for r in [robot] if robot is not None else self.robots.values():
            status = BridgeStatus()
            status.header.stamp = self.get_clock().now().to_msg()
            status.header.frame_id = f'{r.name}/base_link'
            status.herder_name = r.name
            status.driving = r.driving
            status.step = self.phase.step if self.phase is not None else 0
            status.fault = r.stopped_because if r.stopped_because != 'starting' else ''
            r.status_pub.publish(status)

    def _publish_diagnostics(self):
        rates = self.pose_rates.rates(self._steady_now())
        statuses = []
        for r in self.robots.values():
            fault = r.stopped_because if r.stopped_because != 'starting' else ''
            level = diagnostics.WARN if fault else diagnostics.OK
            message = f'stopped: {fault}' if fault else ('driving' if r.driving else 'holding')
            statuses.append(
                diagnostics.status(
                    f'{self.get_fully_qualified_name()}: {r.name}',
                    r.name,
                    level,
                    message,
                    {
                        'accepted poses [Hz]': rates.get(r.name, 0.0),
                        'driving': r.driving,
                        'phase step': self.phase.step if self.phase is not None else 'none',
                        'operator stop': self.operator_stop,
                        'watchdog': fault or 'ok',
                    },
                )
            )
        self.diagnostics_pub.publish(diagnostics.array(self.get_clock().now().to_msg(), statuses))

    def _show_phase(self, robot: _Robot, always: bool = False, now: float | None = None):
        """
        Show the phase being acted on on the LED (magenta: stopped by the watchdog).

        Sent when it changes, and (``always``) with every phase flag.
        """
        fault = bool(robot.stopped_because) and robot.stopped_because != 'starting'
        phase = self.expiry.phase(self._ros_now() if now is None else now) if self.phase else 0
        colour = phase_colour(phase, fault)
        if always or colour != robot.led_colour:
            robot.led_colour = colour
            robot.led_pub.publish(ColorRGBA(r=colour[0], g=colour[1], b=colour[2], a=1.0))


def main(args=None):
    return run_node(MocapBridge, 'mocap_bridge', args)


if __name__ == '__main__':
    sys.exit(main())
