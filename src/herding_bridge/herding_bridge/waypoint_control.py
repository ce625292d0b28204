"""
Waypoint tracking for one omnidirectional herder: pose + waypoint -> body twist.

World frame: the motion-capture frame, z up; the herder's yaw is its body x axis
measured counter-clockwise from world x. The translational command is proportional
to the position error, capped at ``max_speed`` (the planner's v_r: the caging
guarantee assumes no herder moves faster), and rotated into the body frame; the
heading is held at ``heading`` by a proportional yaw-rate command. Plain Python floats:
it runs on every pose on a Raspberry Pi. Units: metres, seconds, radians.
"""

from __future__ import annotations

from dataclasses import dataclass
import math


def wrap_angle(angle: float) -> float:
    """Return the angle in (-pi, pi]."""
    return math.atan2(math.sin(angle), math.cos(angle))


def world_to_body(vx: float, vy: float, yaw: float) -> tuple[float, float]:
    """Return a world-frame planar vector expressed in the body frame of a robot at ``yaw``."""
    c, s = math.cos(yaw), math.sin(yaw)
    return c * vx + s * vy, -s * vx + c * vy


@dataclass(frozen=True)
class WaypointController:
    # Proportional gain [1/s]: a herder must settle on a waypoint within the planner's
    # settle_time (0.3 s). From where the speed cap ends (v_r / gain) to the tolerance takes
    # ln(v_r / (gain tolerance)) / gain: 0.12 s at 20; at 5 it took 0.74 s, and the short
    # herding phases of a thin cage ended with a quarter of each step done.
    gain: float = 20.0
    max_speed: float = 0.2  # v_r [m/s]
    # Closer than this counts as arrived [m]. Above mocap noise (VICON: well under a
    # millimetre), and small: near a thin cage the planner's steps are a few millimetres,
    # and at 5 mm the herders stood still while one half step was sent for half an hour.
    tolerance: float = 0.001
    heading: float = 0.0  # yaw to hold [rad]
    heading_gain: float = 2.0  # [1/s]
    max_yaw_rate: float = 1.0  # [rad/s]

    def __post_init__(self):
        for name in ('gain', 'max_speed', 'heading_gain', 'max_yaw_rate'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f'{name} must be a positive number, got {value!r}')
        if not (math.isfinite(self.tolerance) and self.tolerance >= 0):
            raise ValueError(f'tolerance must be a number >= 0, got {self.tolerance!r}')

    def world_velocity(
        self, position, waypoint, speed_limit: float | None = None
    ) -> tuple[float, float]:
        """Proportional velocity toward the waypoint [m/s], capped at the speed limit."""
        ex, ey = float(waypoint[0]) - float(position[0]), float(waypoint[1]) - float(position[1])
        distance = math.hypot(ex, ey)
        if distance <= self.tolerance:
            return 0.0, 0.0
        cap = (
            self.max_speed
            if speed_limit is None or speed_limit <= 0
            else min(self.max_speed, speed_limit)
        )
        speed = min(self.gain * distance, cap)
        return ex * (speed / distance), ey * (speed / distance)

    def body_twist(
        self, position, yaw: float, waypoint, speed_limit: float | None = None
    ) -> tuple[float, float, float]:
        """(vx, vy, wz) in the body frame [m/s, m/s, rad/s]."""
        vx, vy = self.world_velocity(position, waypoint, speed_limit)
        bx, by = world_to_body(float(vx), float(vy), yaw)
        wz = self.heading_gain * wrap_angle(self.heading - yaw)
        return bx, by, max(-self.max_yaw_rate, min(self.max_yaw_rate, wz))
