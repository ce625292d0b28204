"""
Is the herder's motion-capture pose fit to steer by? Invalid or stale poses stop it.

Motion-capture bridges report an occluded subject in ways that look like data: the
origin with an identity (or NaN) orientation, NaN positions, or a stream that simply
stops. A pose is rejected when

* a coordinate or the quaternion is not finite, or the quaternion is far from unit;
* the position is exactly the origin (what VICON-style bridges send on occlusion);
* it jumps from the last accepted pose faster than the robot can move
  (``max_speed``, plus ``jump_slack`` for noise); a pose that jumped is accepted only
  after ``confirm`` consecutive poses agree with it (a robot that was really carried
  somewhere), or with ``confirm=None`` never: the subject is unseen until a pose is
  plausible again from the last accepted one, over at most ``max_gap`` s of motion (a
  robot told to hold while it is unseen cannot have gone farther);

and the robot is *stale* when the last accepted pose is older than ``pose_timeout``.
Times are seconds on one clock (the stamps'); positions metres. Only the standard
library: this runs on the herders' Raspberry Pis.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from herding_common.frames import yaw_from_quaternion


@dataclass
class Pose2D:
    x: float
    y: float
    yaw: float
    stamp: float  # [s]


class PoseWatchdog:
    def __init__(
        self,
        pose_timeout: float = 0.1,
        max_speed: float = 1.0,
        confirm: int | None = 3,
        jump_slack: float = 0.05,
        max_gap: float = math.inf,
    ):
        if not (
            pose_timeout > 0
            and max_speed > 0
            and (confirm is None or confirm >= 1)
            and jump_slack >= 0
            and max_gap > 0
        ):
            raise ValueError(
                'pose_timeout, max_speed and max_gap must be > 0, confirm >= 1 or None, '
                'jump_slack >= 0'
            )
        self.pose_timeout = pose_timeout
        self.max_speed = max_speed
        self.confirm = confirm
        self.jump_slack = jump_slack  # noise allowance on top of max_speed * dt [m]
        self.max_gap = max_gap  # [s] of motion a jump may be explained by
        self.last: Pose2D | None = None
        self._candidate: Pose2D | None = None
        self._agreeing = 0
        self.last_problem = 'no pose received yet'

    def offer(
        self,
        x: float,
        y: float,
        z: float,
        qx: float,
        qy: float,
        qz: float,
        qw: float,
        stamp: float,
    ) -> str:
        """Check one pose; '' if accepted, else why it was rejected."""
        problem = self._problem(x, y, z, qx, qy, qz, qw, stamp)
        if problem:
            self.last_problem = problem
            return problem
        pose = Pose2D(x, y, yaw_from_quaternion(qx, qy, qz, qw), stamp)
        if self.last is not None and not self._plausible(self.last, pose):
            if self._candidate is not None and self._plausible(self._candidate, pose):
                self._agreeing += 1
            else:
                self._agreeing = 1
            self._candidate = pose
            if self.confirm is None or self._agreeing < self.confirm:
                self.last_problem = (
                    f'pose jumped {math.hypot(x - self.last.x, y - self.last.y):.3f} m '
                    f'in {max(0.0, stamp - self.last.stamp):.3f} s (faster than {self.max_speed} '
                    'm/s)'
                )
                return self.last_problem
        self.last, self._candidate, self._agreeing = pose, None, 0
        return ''

    def _plausible(self, before: Pose2D, after: Pose2D) -> bool:
        dt = min(max(0.0, after.stamp - before.stamp), self.max_gap)
        return (
            math.hypot(after.x - before.x, after.y - before.y)
            <= self.max_speed * dt + self.jump_slack
        )

    def _problem(self, x, y, z, qx, qy, qz, qw, stamp) -> str:
        values = (x, y, z, qx, qy, qz, qw, stamp)
        if not all(math.isfinite(v) for v in values):
            return 'pose has a NaN or infinite value (occluded subject?)'
        if x == 0.0 and y == 0.0 and z == 0.0:
            return 'pose is exactly at the origin (how motion capture reports an occluded subject)'
        norm = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
        if abs(norm - 1.0) > 0.1:
            return f'orientation quaternion has norm {norm:.3f}, not 1'
        if self.last is not None and stamp < self.last.stamp:
            return (
                f'pose stamp {stamp:.3f} s is older than the last accepted one '
                f'({self.last.stamp:.3f} s)'
            )
        return ''

    @property
    def jumped(self) -> bool:
        """Whether the latest poses jumped away from the last accepted one (not yet confirmed)."""
        return self._candidate is not None

    def fresh_pose(self, now: float) -> Pose2D | None:
        """Return the last accepted pose if younger than ``pose_timeout`` at ``now``, else None."""
        if self.last is None:
            return None
        if now - self.last.stamp > self.pose_timeout:
            self.last_problem = (
                f'pose is stale ({now - self.last.stamp:.3f} s old, timeout {self.pose_timeout} s)'
            )
            return None
        if self._candidate is not None:  # an unconfirmed jump: do not steer by the old pose
            return None
        return self.last
