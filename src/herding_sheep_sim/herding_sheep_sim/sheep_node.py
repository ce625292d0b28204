"""
Sheep node: each sheep's velocity command from the phase flag and the motion-capture poses.

subscribes  vicon/<name>/<name>    geometry_msgs/PoseStamped of every herder and sheep
                                   (sensor-data QoS)
            herding/phase          herding_msgs/Phase
publishes   <sheep>/cmd_vel        geometry_msgs/TwistStamped, frame ``world``

The models are in sheep_behaviours.py. The flock acts on the phase the herders show: a
HERDING phase that has run its duration without a new phase counts as REPULSION
(herding_common.phase_expiry, as the bridges do). A sheep whose own pose is missing or invalid, or
that cannot see every herder, is commanded to stand still (and the reason logged); a herder
whose pose jumps faster than ``herder_max_plausible_speed`` is unseen until its pose is
plausible again, or until ``herder_jump_confirm`` poses in a row have agreed with the jump.
Run it with ``use_sim_time: true`` against the simulated world; on real sheep robots
their own bridge would execute the commands.
"""

from __future__ import annotations

import sys

from geometry_msgs.msg import PoseStamped, TwistStamped
from herding_common import topics
from herding_common.frames import WORLD_FRAME
from herding_common.node_runner import run_node
from herding_common.parameters import declare_parameters, Param
from herding_common.phase_expiry import PhaseExpiry
from herding_common.qos import PLAN_QOS
from herding_common.subject_poses import SubjectPoses
from herding_msgs.msg import Phase
from herding_planner.planning.maps import map_from_spec
from herding_sheep_sim.sheep_behaviours import Flock, FlockSettings
import numpy as np
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data

_FLOCK = FlockSettings()  # the sheep model's defaults, one place for both

PARAMETERS = (
    Param(
        'map', 'lab_narrow_passage', 'shipped map name or YAML file (obstacles the sheep avoid)'
    ),
    Param('sheep_names', ['sheep_0', 'sheep_1'], 'sheep subject names'),
    Param(
        'herder_names', ['herder_0', 'herder_1', 'herder_2', 'herder_3'], 'herder subject names'
    ),
    Param(
        'frame_id',
        WORLD_FRAME,
        'frame of the incoming poses (others are refused) and of the commands',
    ),
    Param(
        'modes',
        ['wander'],
        'per sheep (or one for all): wander | escape | away_from_goal | module:Class',
    ),
    Param(
        'herding_speed',
        _FLOCK.herding_speed,
        'v_s^H: sheep speed while the herders move [m/s]',
        0.0,
        10.0,
    ),
    Param('repulsion_speed', _FLOCK.repulsion_speed, 'v_R of eq. (6) [m/s]', 0.0, 10.0),
    Param('spacing', _FLOCK.spacing, 'sheep keep this far apart [m]', 0.0, 100.0),
    Param('robot_radius', _FLOCK.robot_radius, 'sheep disc radius [m]', 0.0, 10.0),
    Param('control_rate', 20.0, 'commands per second of (simulated) time [Hz]', 0.1, 1000.0),
    Param('pose_timeout', 0.5, 'older poses are not used [s]', 1e-3, 60.0),
    Param(
        'herder_max_plausible_speed',
        0.5,
        "a herder's pose moving faster than this is a mocap glitch: the sheep stand still "
        'until it is plausible again, rather than flee a herder that is not there [m/s]',
        1e-3,
        100.0,
    ),
    Param(
        'herder_jump_confirm',
        500,
        "poses in a row that confirm a herder's jump (the herder was really carried "
        "there): 5 s at the lab's 100 Hz, the planner's herder_lost_timeout",
        1,
        1_000_000,
    ),
    Param('seed', 0, 'seed of the random behaviours', 0, 2**31 - 1),
)


class SheepNode(Node):
    """The simulated sheep: one velocity command per sheep and control tick."""

    def __init__(self, **kwargs):
        super().__init__('sheep', **kwargs)
        p = declare_parameters(self, PARAMETERS)
        self.sheep_names, self.herder_names = list(p['sheep_names']), list(p['herder_names'])
        self.flock = Flock(
            self.sheep_names,
            list(p['modes']),
            map_from_spec(p['map']),
            FlockSettings(
                p['herding_speed'], p['repulsion_speed'], p['spacing'], p['robot_radius']
            ),
            p['seed'],
        )
        # A herder's pose that jumps is a glitch until it has stayed for herder_jump_confirm
        # poses: a sheep that fled the phantom herder would leave the real cage.
        self.poses = SubjectPoses(
            self.herder_names + self.sheep_names,
            p['pose_timeout'],
            frame_id=p['frame_id'],
            robots=self.herder_names,
            robot_max_speed=p['herder_max_plausible_speed'],
            robot_confirm=p['herder_jump_confirm'],
        )
        self.frame_id = p['frame_id']
        for name in self.herder_names + self.sheep_names:
            self.create_subscription(
                PoseStamped,
                topics.mocap_pose(name),
                lambda msg, n=name: self._on_pose(n, msg),
                qos_profile_sensor_data,
            )
        self.phase: int | None = None
        self.expiry = PhaseExpiry()
        self.create_subscription(Phase, topics.PHASE, self._on_phase, PLAN_QOS)
        self.cmd_pubs = [
            self.create_publisher(TwistStamped, topics.cmd_vel(n), 10) for n in self.sheep_names
        ]
        self.dt = 1.0 / p['control_rate']
        self._last_problem = ''
        self.create_timer(self.dt, self._tick)
        self.get_logger().info(f'sheep {self.sheep_names} with modes {self.flock.modes}')

    def _on_pose(self, name: str, msg: PoseStamped):
        problem = self.poses.offer_msg(name, msg)
        if problem:
            self._report(problem)

    def _on_phase(self, msg: Phase):
        changed = msg.phase != self.phase
        self.phase = msg.phase
        self.expiry.update(
            msg.phase, msg.step, msg.duration, self.get_clock().now().nanoseconds * 1e-9
        )
        if changed:  # act on a new phase at once, not at the next tick
            self._tick()

    def _tick(self):
        now = self.get_clock().now().nanoseconds * 1e-9
        phase = self.expiry.phase(now)
        herders, missing_h = self.poses.positions(self.herder_names, now)
        sheep, missing_s = self.poses.positions(self.sheep_names, now)
        velocities = np.zeros((len(self.sheep_names), 2))
        if missing_h:
            self._report(f'no fresh pose of herders {missing_h}: sheep stand still')
        elif missing_s:
            self._report(f'no fresh pose of sheep {missing_s}: they stand still')
            ok = [i for i, n in enumerate(self.sheep_names) if n not in missing_s]
            if ok:
                velocities[ok] = self.flock.velocities(phase, sheep[ok], herders, now, self.dt)
        else:
            velocities = self.flock.velocities(phase, sheep, herders, now, self.dt)
            self._last_problem = ''
        stamp = self.get_clock().now().to_msg()
        for pub, (vx, vy) in zip(self.cmd_pubs, velocities):
            cmd = TwistStamped()
            cmd.header.stamp = stamp
            cmd.header.frame_id = self.frame_id
            cmd.twist.linear.x, cmd.twist.linear.y = float(vx), float(vy)
            pub.publish(cmd)

    def _report(self, problem: str):
        if problem != self._last_problem:
            self._last_problem = problem
            self.get_logger().warning(problem)


def main(args=None):
    return run_node(SheepNode, 'sheep', args)


if __name__ == '__main__':
    sys.exit(main())
