"""Helpers for node tests: build and stream the messages the herding nodes exchange."""

from __future__ import annotations

import math

from geometry_msgs.msg import Point, PoseStamped
from herding_msgs.msg import Phase, TeamWaypoints
from rclpy.qos import qos_profile_sensor_data


def pose_msg(node, x: float, y: float, yaw: float = 0.0, stamp=None) -> PoseStamped:
    msg = PoseStamped()
    msg.header.stamp = stamp or node.get_clock().now().to_msg()
    msg.header.frame_id = 'world'
    msg.pose.position.x, msg.pose.position.y = float(x), float(y)
    msg.pose.orientation.z, msg.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return msg


def phase_msg(node, phase: int, step: int = 0, duration: float = 0.0) -> Phase:
    msg = Phase()
    msg.header.stamp = node.get_clock().now().to_msg()
    msg.phase, msg.step, msg.duration = phase, step, duration
    return msg


def waypoints_msg(node, step: int, targets: dict, max_speed: float = 0.2) -> TeamWaypoints:
    msg = TeamWaypoints()
    msg.header.stamp = node.get_clock().now().to_msg()
    msg.step = step
    msg.herder_names = list(targets)
    msg.targets = [Point(x=float(x), y=float(y)) for x, y in targets.values()]
    msg.max_speed = max_speed
    return msg


class Streamer:
    """Publishes whatever ``make()`` returns at ``rate`` Hz from a timer of ``node``."""

    def __init__(self, node, msg_type, topic: str, rate: float, make, qos=10):
        self.make = make
        self.publisher = node.create_publisher(msg_type, topic, qos)
        self.timer = node.create_timer(1.0 / rate, self._tick)

    def _tick(self):
        msg = self.make()
        if msg is not None:
            self.publisher.publish(msg)


def stream_poses(node, positions: dict, rate: float = 50.0) -> list[Streamer]:
    """
    Stream a mocap pose per subject of ``positions`` (name -> (x, y) [m]).

    Read at every tick: change an entry and the stream follows.
    """
    return [
        Streamer(
            node,
            PoseStamped,
            f'/vicon/{name}/{name}',
            rate,
            lambda n=name: pose_msg(node, *positions[n]),
            qos_profile_sensor_data,
        )
        for name in positions
    ]
