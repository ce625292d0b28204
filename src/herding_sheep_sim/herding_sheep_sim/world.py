"""
The simulated world: robots as discs that execute velocity commands (no ROS).

Every body (herder or sheep) is a disc of radius ``robot_radius`` [m] with a speed
limit [m/s]. A command holds until it is replaced or older than the body's
``command_timeout``, else the world's (then the robot stops, as a robot's motor driver
would). A sheep's command is one decision of its model for one control period: give
sheep a timeout of a few periods, so that a sheep node that stalls leaves its sheep
standing instead of running on along a heading that has gone stale. Herders are commanded in
their body frame (the bridge's cmd_vel), sheep in the world frame. A step moves each
body by its (speed-limited) velocity; a move that would put a disc into an obstacle,
outside the bounds or into another disc is reduced to its slide along one axis, or
cancelled. World frame: x, y in metres, yaw in radians counter-clockwise, z up.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math

from herding_planner.planning.workspace import Workspace
import numpy as np
import shapely

HERDER, SHEEP = 'herder', 'sheep'


@dataclass
class Body:
    name: str
    kind: str
    x: float
    y: float
    yaw: float = 0.0
    max_speed: float = 0.3
    command: tuple[float, float, float] = (0.0, 0.0, 0.0)  # vx, vy [m/s], wz [rad/s]
    command_frame: str = 'world'
    command_time: float = -math.inf
    path: float = field(default=0.0)  # distance travelled [m]
    command_timeout: float | None = None  # [s]; None: the world's


class World:
    def __init__(
        self,
        workspace: Workspace,
        bodies: list[Body],
        robot_radius: float = 0.12,
        command_timeout: float = 0.5,
        max_yaw_rate: float = 2.0,
    ):
        names = [b.name for b in bodies]
        if len(set(names)) != len(names):
            raise ValueError(f'body names must be unique, got {names}')
        self.workspace = workspace
        # The free space for discs of our radius (the map's may differ).
        free = workspace.bounds.buffer(-robot_radius)
        if workspace.obstacles:
            free = free.difference(shapely.union_all(workspace.obstacles).buffer(robot_radius))
        shapely.prepare(free)
        self._free = free
        self.bodies = {b.name: b for b in bodies}
        self.robot_radius = robot_radius
        self.command_timeout = command_timeout
        self.max_yaw_rate = max_yaw_rate
        self.time = 0.0
        blocked = [b.name for b in bodies if not self.is_free(b.x, b.y)]
        if blocked:
            raise ValueError(f'bodies {blocked} start inside an obstacle or outside the map')

    def is_free(self, x: float, y: float) -> bool:
        return bool(shapely.intersects_xy(self._free, x, y))

    def command(self, name: str, vx: float, vy: float, wz: float, frame: str) -> str:
        """Set a body's velocity command; '' if accepted, else why not."""
        body = self.bodies.get(name)
        if body is None:
            return f'no body named {name!r}'
        if not all(math.isfinite(v) for v in (vx, vy, wz)):
            body.command, body.command_time = (0.0, 0.0, 0.0), self.time
            return f'command for {name} is not finite ({vx}, {vy}, {wz}): stopped'
        body.command, body.command_frame, body.command_time = (vx, vy, wz), frame, self.time
        return ''

    def _world_velocity(self, body: Body) -> tuple[float, float, float]:
        timeout = self.command_timeout if body.command_timeout is None else body.command_timeout
        if self.time - body.command_time > timeout:
            return 0.0, 0.0, 0.0
        vx, vy, wz = body.command
        if body.command_frame != 'world':
            c, s = math.cos(body.yaw), math.sin(body.yaw)
            vx, vy = c * vx - s * vy, s * vx + c * vy
        speed = math.hypot(vx, vy)
        if speed > body.max_speed:
            vx, vy = vx * body.max_speed / speed, vy * body.max_speed / speed
        return vx, vy, max(-self.max_yaw_rate, min(self.max_yaw_rate, wz))

    def step(self, dt: float) -> None:
        if not dt > 0:
            raise ValueError(f'dt must be > 0, got {dt}')
        velocities = {name: self._world_velocity(b) for name, b in self.bodies.items()}
        for name, body in self.bodies.items():
            vx, vy, wz = velocities[name]
            body.yaw = math.atan2(math.sin(body.yaw + wz * dt), math.cos(body.yaw + wz * dt))
            dx, dy = vx * dt, vy * dt
            if dx == 0.0 and dy == 0.0:
                continue
            for mx, my in ((dx, dy), (dx, 0.0), (0.0, dy)):
                if (mx or my) and self._may_move(body, body.x + mx, body.y + my):
                    body.x += mx
                    body.y += my
                    body.path += math.hypot(mx, my)
                    break
        self.time += dt

    def _may_move(self, body: Body, x: float, y: float) -> bool:
        if not self.is_free(x, y):
            return False
        limit = 2.0 * self.robot_radius
        for other in self.bodies.values():
            if other is body:
                continue
            after = math.hypot(x - other.x, y - other.y)
            # Discs may not overlap more than they already do (so two that start
            # overlapping can still separate).
            if after < limit and after < math.hypot(body.x - other.x, body.y - other.y):
                return False
        return True

    def positions(self, names) -> np.ndarray:
        return np.array([[self.bodies[n].x, self.bodies[n].y] for n in names]).reshape(-1, 2)
