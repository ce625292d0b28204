"""
Simulated world node: stands in for the robots and the motion-capture system.

subscribes  <name>/cmd_vel        geometry_msgs/TwistStamped for every herder (body frame,
                                  from its bridge) and every sheep (world frame, from the
                                  sheep node)
publishes   vicon/<name>/<name>   geometry_msgs/PoseStamped, frame ``world``, z up, sensor-data
                                  QoS, at ``rate`` Hz of simulated time (noise, latency,
                                  dropout, faults: see mocap.py)
            /clock                rosgraph_msgs/Clock: the simulated time, for
                                  ``use_sim_time`` nodes
            simulation/state      herding_msgs/SimulationState at ``state_rate`` Hz of simulated
                                  time: the ground truth beside the last delivered poses (what
                                  the mission log records and the escape check judges)

Simulated time advances by 1/rate per tick; ticks come ``real_time_factor`` times
faster than real time (a loaded machine runs slower, never less exactly). This node
keeps wall time itself: it is the clock.
"""

from __future__ import annotations

import math
import sys

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, PoseStamped, TwistStamped
from herding_common import topics
from herding_common.frames import WORLD_FRAME
from herding_common.node_runner import run_node
from herding_common.parameters import declare_parameters, Param
from herding_msgs.msg import SimulationState
from herding_planner.planning.maps import map_from_spec
from herding_sheep_sim.mocap import MocapFault, MocapModel
from herding_sheep_sim.scenario import default_start
from herding_sheep_sim.world import Body, HERDER, SHEEP, World
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data, QoSProfile
from rosgraph_msgs.msg import Clock as ClockMsg


def to_time(t: float) -> Time:
    sec = math.floor(t)
    return Time(sec=int(sec), nanosec=min(999_999_999, int(round((t - sec) * 1e9))))


def _pairs(values, what: str, count: int):
    values = list(values)
    if len(values) != 2 * count:
        raise ValueError(f'{what} needs {2 * count} numbers (x, y per robot), got {len(values)}')
    return [(values[2 * i], values[2 * i + 1]) for i in range(count)]


PARAMETERS = (
    Param('map', 'lab_narrow_passage', 'shipped map name or YAML file'),
    Param(
        'herder_names', ['herder_0', 'herder_1', 'herder_2', 'herder_3'], 'herder subject names'
    ),
    Param('sheep_names', ['sheep_0', 'sheep_1'], 'sheep subject names'),
    Param('frame_id', WORLD_FRAME, 'frame of the published poses'),
    Param(
        'herder_start',
        [0.0],
        "x0, y0, x1, y1, ... [m]; [0.0] = a ring around the map's start sheep",
    ),
    Param('sheep_start', [0.0], "x0, y0, ... [m]; [0.0] = a cluster at the map's start sheep"),
    Param('robot_radius', 0.12, 'disc radius of every robot [m]', 0.0, 10.0),
    Param('herder_max_speed', 0.3, "herders' physical speed limit [m/s]", 0.0, 10.0),
    Param('sheep_max_speed', 0.25, "sheep's physical speed limit [m/s]", 0.0, 10.0),
    Param('command_timeout', 0.5, 'a herder stops when its last command is older [s]', 1e-3, 60.0),
    Param(
        'sheep_command_timeout',
        0.15,
        'a sheep stops when its last command is older [s]: a few of the sheep '
        "node's control periods, so that a stalled sheep node does not leave "
        'its sheep running on a stale heading',
        1e-3,
        60.0,
    ),
    Param('rate', 100.0, 'simulation step and pose rate [Hz of simulated time]', 1.0, 10000.0),
    Param(
        'state_rate',
        10.0,
        'rate of /simulation/state, the ground truth [Hz of simulated time]',
        0.1,
        1000.0,
    ),
    Param('real_time_factor', 1.0, 'simulated seconds per wall second', 1e-3, 1000.0),
    Param('mocap_noise', 0.0, 'standard deviation of the position noise [m]', 0.0, 1.0),
    Param('mocap_latency', 0.0, 'delay of every pose [s]', 0.0, 10.0),
    Param('mocap_dropout', 0.0, 'probability that a pose is lost', 0.0, 0.999),
    Param('mocap_faults', [''], 'subject:kind:start:end with kind origin|nan|stop|jump'),
    Param('seed', 0, 'seed of the mocap noise and dropout', 0, 2**31 - 1),
)


class SimulatedWorld(Node):
    """The simulated robots and motion capture, and the clock."""

    def __init__(self, **kwargs):
        super().__init__('simulated_world', **kwargs)
        p = declare_parameters(self, PARAMETERS)
        self.frame_id = p['frame_id']
        herding_map = map_from_spec(p['map'])
        herders, sheep = list(p['herder_names']), list(p['sheep_names'])
        if len(herders + sheep) != len(set(herders + sheep)) or '' in herders + sheep:
            raise ValueError(f'subject names must be unique and not empty: {herders + sheep}')
        if list(p['herder_start']) == [0.0] or list(p['sheep_start']) == [0.0]:
            ring, cluster = default_start(herding_map, len(herders), len(sheep))
        h_start = (
            ring.tolist()
            if list(p['herder_start']) == [0.0]
            else _pairs(p['herder_start'], 'herder_start', len(herders))
        )
        s_start = (
            cluster.tolist()
            if list(p['sheep_start']) == [0.0]
            else _pairs(p['sheep_start'], 'sheep_start', len(sheep))
        )
        for name in (
            'rate',
            'real_time_factor',
            'herder_max_speed',
            'sheep_max_speed',
            'command_timeout',
            'sheep_command_timeout',
        ):
            if not p[name] > 0:
                raise ValueError(f'{name} must be > 0, got {p[name]}')
        bodies = [
            Body(n, HERDER, x, y, max_speed=p['herder_max_speed'])
            for n, (x, y) in zip(herders, h_start)
        ] + [
            Body(
                n,
                SHEEP,
                x,
                y,
                max_speed=p['sheep_max_speed'],
                command_timeout=p['sheep_command_timeout'],
            )
            for n, (x, y) in zip(sheep, s_start)
        ]
        self.world = World(herding_map.workspace, bodies, p['robot_radius'], p['command_timeout'])
        faults = tuple(MocapFault.parse(f) for f in p['mocap_faults'] if f)
        for fault in faults:
            if fault.subject not in herders + sheep:
                raise ValueError(
                    f'mocap fault for {fault.subject!r}: no such subject (subjects: '
                    f'{herders + sheep})'
                )
        self.mocap = MocapModel(
            p['mocap_noise'], p['mocap_latency'], p['mocap_dropout'], faults, p['seed']
        )
        self.dt = 1.0 / p['rate']
        self.names = herders + sheep
        self.state_period = 1.0 / p['state_rate']
        self._next_state = 0.0
        self._delivered = dict.fromkeys(self.names, (math.nan, math.nan, math.nan))
        self.state_pub = self.create_publisher(SimulationState, topics.SIMULATION_STATE, 10)
        self.clock_pub = self.create_publisher(ClockMsg, topics.CLOCK, QoSProfile(depth=10))
        self.pose_pubs = {
            n: self.create_publisher(PoseStamped, topics.mocap_pose(n), qos_profile_sensor_data)
            for n in herders + sheep
        }
        self._pose_msgs = {n: PoseStamped() for n in herders + sheep}
        for msg in self._pose_msgs.values():
            msg.header.frame_id = self.frame_id
        for n in herders + sheep:
            frame = 'body' if n in herders else 'world'
            self.create_subscription(
                TwistStamped,
                topics.cmd_vel(n),
                lambda msg, n=n, f=frame: self._on_command(n, f, msg),
                10,
            )
        self._warned: set[str] = set()
        # Wall-clock ticks: this node is the clock, so it must not follow /clock itself.
        self.create_timer(
            self.dt / p['real_time_factor'],
            self._tick,
            clock=Clock(clock_type=ClockType.STEADY_TIME),
        )
        self.get_logger().info(
            f"world '{herding_map.name}': herders {herders}, sheep {sheep}, "
            f'{p["rate"]} Hz, real-time factor {p["real_time_factor"]}'
        )

    def _on_command(self, name: str, frame: str, msg: TwistStamped):
        t = msg.twist
        problem = self.world.command(name, t.linear.x, t.linear.y, t.angular.z, frame)
        if problem and name not in self._warned:
            self._warned.add(name)
            self.get_logger().error(problem)

    def _tick(self):
        self.world.step(self.dt)
        # Times to the nanosecond of the stamps: a fault scheduled to end at 5.5 s must not be
        # active at 5.4999999999 s (summed steps) in a pose stamped 5.5 s.
        now = round(self.world.time, 9)
        self.clock_pub.publish(ClockMsg(clock=to_time(now)))
        self.mocap.capture(now, {n: (b.x, b.y, b.yaw) for n, b in self.world.bodies.items()})
        for sample in self.mocap.deliver(now):
            msg = self._pose_msgs[
                sample.subject
            ]  # one per subject, refilled: building one costs more
            msg.header.stamp = to_time(sample.stamp)
            msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = sample.position
            o = msg.pose.orientation
            o.x, o.y, o.z, o.w = sample.orientation
            self.pose_pubs[sample.subject].publish(msg)
            self._delivered[sample.subject] = sample.position
        if now >= self._next_state - 1e-9:
            self._next_state = now + self.state_period
            self._publish_state(now)

    def _publish_state(self, now: float):
        msg = SimulationState(names=self.names)
        msg.header.stamp = to_time(now)
        msg.header.frame_id = self.frame_id
        bodies = self.world.bodies
        msg.true_positions = [
            Point(x=float(bodies[n].x), y=float(bodies[n].y)) for n in self.names
        ]
        msg.measured_positions = [
            Point(x=float(x), y=float(y), z=float(z))
            for x, y, z in (self._delivered[n] for n in self.names)
        ]
        self.state_pub.publish(msg)


def main(args=None):
    return run_node(SimulatedWorld, 'simulated_world', args)


if __name__ == '__main__':
    sys.exit(main())
