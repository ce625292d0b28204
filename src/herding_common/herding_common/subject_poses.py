"""
The latest valid motion-capture position of each subject, and which are missing.

No ROS in the logic; ``offer_msg`` reads a geometry_msgs/PoseStamped by duck typing.

A pose is kept only if it is known, no farther than ``outside_tolerance`` outside the
map's ``extent`` (a subject mistaken for another, a wrong frame) and passes the
herders' own pose watchdog (herding_common.pose_watchdog): finite, a unit quaternion,
not exactly the origin (how VICON-style bridges report an occluded subject), and not a
jump faster than ``max_speed`` unless ``confirm`` poses in a row agree with it (25: a
quarter second at 100 Hz; the bridge, steering one robot, confirms sooner, but the
planner must not re-plan the cage around a glitch). The ``robots`` (the herders, which
hold while one of them is unseen) are stricter: no number of poses confirms a jump
faster than ``robot_max_speed``; the robot is unseen until its pose is plausible again
from its last kept one (over at most ``timeout`` s of motion), and a pose that stays
where it jumped leaves it unseen (the planner fails it after ``herder_lost_timeout``), or,
with ``robot_confirm`` set, is taken after that many poses in a row agree with it (the
simulated sheep: a herder really carried away is seen there in the end).
While a jump is unconfirmed, and
once the latest kept pose is older than ``timeout`` s, the subject counts as missing. With
``frame_id`` set, a message in another frame is refused like a NaN pose. A pose older than the
latest kept one is ignored.
Times are the poses' stamps [s]; positions metres.
"""

from __future__ import annotations

import math

from herding_common.pose_watchdog import PoseWatchdog
from herding_common.stamps import stamp_seconds
import numpy as np


class SubjectPoses:
    def __init__(
        self,
        names: list[str],
        timeout: float,
        extent=None,
        outside_tolerance: float = 0.3,
        max_speed: float = 1.0,
        confirm: int = 25,
        frame_id: str | None = None,
        robots=(),
        robot_max_speed: float = 0.5,
        robot_confirm: int | None = None,
    ):
        if len(set(names)) != len(names):
            raise ValueError(f'subject names must be unique, got {names}')
        if not timeout > 0:
            raise ValueError(f'pose timeout must be > 0, got {timeout}')
        self.timeout = timeout
        self.extent = (
            None if extent is None else tuple(float(v) for v in extent)
        )  # xmin, ymin, xmax, ymax [m]
        self.outside_tolerance = outside_tolerance
        self.names = list(names)
        self.frame_id = frame_id  # the frame poses must be in; None: any
        robots = set(robots)
        if robots - set(names):
            raise ValueError(f'robots {sorted(robots - set(names))} are not among the subjects')
        self._watchdogs = {
            name: (
                PoseWatchdog(
                    pose_timeout=timeout,
                    max_speed=robot_max_speed,
                    confirm=robot_confirm,
                    max_gap=timeout,
                )
                if name in robots
                else PoseWatchdog(pose_timeout=timeout, max_speed=max_speed, confirm=confirm)
            )
            for name in names
        }

    def offer(self, name: str, x: float, y: float, z: float, q, stamp: float) -> str:
        """'' if kept (or an older pose, ignored), else the problem."""
        watchdog = self._watchdogs.get(name)
        if watchdog is None:
            return f'pose of unknown subject {name!r}'
        if watchdog.last is not None and math.isfinite(stamp) and stamp < watchdog.last.stamp:
            return ''
        if self.extent is not None and math.isfinite(x) and math.isfinite(y):
            xmin, ymin, xmax, ymax = self.extent
            d = self.outside_tolerance
            if not (xmin - d <= x <= xmax + d and ymin - d <= y <= ymax + d):
                return (
                    f'pose of {name} at ({x:.2f}, {y:.2f}) m is outside the map '
                    f'[{xmin:g}, {ymin:g}, {xmax:g}, {ymax:g}]: ignored'
                )
        problem = watchdog.offer(x, y, z, *q, stamp)
        return f'pose of {name} ignored: {problem}' if problem else ''

    def offer_msg(self, name: str, msg) -> str:
        if self.frame_id is not None and msg.header.frame_id != self.frame_id:
            return (
                f'pose of {name} ignored: it is in frame {msg.header.frame_id!r}, '
                f'not {self.frame_id!r}'
            )
        p, o = msg.pose.position, msg.pose.orientation
        stamp = stamp_seconds(msg.header.stamp)
        return self.offer(name, p.x, p.y, p.z, (o.x, o.y, o.z, o.w), stamp)

    def last_kept(self, name: str) -> tuple[float, float] | None:
        """Return the subject's latest kept position [m], however old (None if it has none)."""
        last = self._watchdogs[name].last
        return None if last is None else (last.x, last.y)

    def jumped(self, name: str) -> bool:
        """Its latest poses jumped away from its last kept one (it is unseen)."""
        return self._watchdogs[name].jumped

    def age(self, name: str, now: float) -> float:
        """Seconds since the subject's latest kept pose (inf if it has never had one)."""
        last = self._watchdogs[name].last
        return math.inf if last is None else now - last.stamp

    def positions(self, names: list[str], now: float) -> tuple[np.ndarray, list[str]]:
        """Return the (k, 2) positions, NaN rows for missing subjects, and the missing's names."""
        out = np.full((len(names), 2), np.nan)
        missing = []
        for i, name in enumerate(names):
            pose = self._watchdogs[name].fresh_pose(now)
            if pose is None:
                missing.append(name)
            else:
                out[i] = pose.x, pose.y
        return out, missing
