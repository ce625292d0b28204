"""The latest valid motion-capture position of each subject, and which are missing (no ROS
in the logic; ``offer_msg`` reads a geometry_msgs/PoseStamped by duck typing).

A pose is kept only if it is finite, not exactly the origin (how VICON-style
bridges report an occluded subject) and, given the map's ``extent``, no farther than
``outside_tolerance`` outside it (a subject mistaken for another, a wrong frame);
positions older than ``timeout`` seconds count as missing. Times are the poses' stamps [s]; positions metres.
"""
from __future__ import annotations

import math

import numpy as np


class SubjectPoses:
    def __init__(self, names: list[str], timeout: float, extent=None, outside_tolerance: float = 0.3):
        if len(set(names)) != len(names):
            raise ValueError(f"subject names must be unique, got {names}")
        if not timeout > 0:
            raise ValueError(f"pose timeout must be > 0, got {timeout}")
        self.timeout = timeout
        self.extent = None if extent is None else tuple(float(v) for v in extent)   # xmin, ymin, xmax, ymax [m]
        self.outside_tolerance = outside_tolerance
        self.latest: dict[str, tuple[float, float, float, float]] = {}   # name -> (x, y, yaw, stamp)
        self.names = list(names)

    def offer(self, name: str, x: float, y: float, z: float, q, stamp: float) -> str:
        """'' if kept, else the problem."""
        if name not in self.names:
            return f"pose of unknown subject {name!r}"
        if not all(math.isfinite(v) for v in (x, y, z, *q, stamp)):
            return f"pose of {name} is not finite (occluded?): ignored"
        if x == 0.0 and y == 0.0 and z == 0.0:
            return f"pose of {name} is exactly the origin (occluded?): ignored"
        if self.extent is not None:
            xmin, ymin, xmax, ymax = self.extent
            d = self.outside_tolerance
            if not (xmin - d <= x <= xmax + d and ymin - d <= y <= ymax + d):
                return (f"pose of {name} at ({x:.2f}, {y:.2f}) m is outside the map "
                        f"[{xmin:g}, {ymin:g}, {xmax:g}, {ymax:g}]: ignored")
        qx, qy, qz, qw = q
        yaw = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        old = self.latest.get(name)
        if old is None or stamp >= old[3]:
            self.latest[name] = (x, y, yaw, stamp)
        return ""

    def offer_msg(self, name: str, msg) -> str:
        p, o = msg.pose.position, msg.pose.orientation
        stamp = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
        return self.offer(name, p.x, p.y, p.z, (o.x, o.y, o.z, o.w), stamp)

    def positions(self, names: list[str], now: float) -> tuple[np.ndarray, list[str]]:
        """(positions (k, 2) with NaN rows for missing subjects, names of the missing)."""
        out = np.full((len(names), 2), np.nan)
        missing = []
        for i, name in enumerate(names):
            pose = self.latest.get(name)
            if pose is None or now - pose[3] > self.timeout:
                missing.append(name)
            else:
                out[i] = pose[:2]
        return out, missing
