"""
Planar poses from motion capture.

The world frame is the motion-capture frame, z up; yaw is measured counter-clockwise from world x.
Plain Python floats (runs on a Pi).
"""

from __future__ import annotations

import math

# The frame every pose in the system is expressed in (frame_id of incoming and
# outgoing stamped messages).
WORLD_FRAME = 'world'


def yaw_from_quaternion(x: float, y: float, z: float, w: float) -> float:
    """Yaw [rad] of a quaternion in ROS (x, y, z, w) order, z up."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def quaternion_from_yaw(yaw: float) -> tuple[float, float, float, float]:
    """Return the (x, y, z, w) quaternion of a rotation by ``yaw`` [rad] about z."""
    return 0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)
