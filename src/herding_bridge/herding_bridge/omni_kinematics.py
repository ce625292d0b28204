"""
Inverse and forward kinematics of a three-wheel omnidirectional ("kiwi") base.

Body frame: x forward, y left, z up (REP 103). Wheel i sits at mount angle theta_i
(measured from body x, counter-clockwise) at distance ``base_radius`` from the centre;
its rollers let it slide along the radius, so it drives only along the tangent
t_i = (-sin theta_i, cos theta_i).

Sign convention: a *positive* wheel speed turns the wheel so that its contact point
pushes the base along +t_i, i.e. counter-clockwise around the base centre. Hence a
pure positive yaw rate gives the same positive speed on every wheel:

    omega_i = (-sin(theta_i) vx + cos(theta_i) vy + base_radius wz) / wheel_radius

Units: m/s and rad/s in, wheel speeds in rad/s, angles in radians, lengths in metres.
Only numpy: this module runs on the herders' Raspberry Pis.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np


@dataclass(frozen=True)
class OmniBase:
    wheel_angles: tuple[float, float, float] = (
        math.pi / 2,
        7 * math.pi / 6,
        11 * math.pi / 6,
    )  # [rad]
    wheel_radius: float = 0.03  # [m]
    base_radius: float = 0.10  # centre to wheel contact [m]
    max_wheel_speed: float = 20.0  # [rad/s]

    def __post_init__(self):
        angles = tuple(float(a) for a in self.wheel_angles)
        if len(angles) != 3 or not all(math.isfinite(a) for a in angles):
            raise ValueError(
                f'wheel_angles must be three finite angles [rad], got {self.wheel_angles!r}'
            )
        object.__setattr__(self, 'wheel_angles', angles)
        for name in ('wheel_radius', 'base_radius', 'max_wheel_speed'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f'{name} must be a positive number, got {value!r}')
        if abs(np.linalg.det(self.matrix)) < 1e-9:
            raise ValueError(f'wheel_angles {angles} do not span the plane (two wheels parallel?)')
        # The rows of J as plain floats: numpy's per-call overhead on three-vectors was
        # most of a command's kinematics time (tens of microseconds; more on a Pi).
        object.__setattr__(
            self, '_rows', tuple(tuple(float(v) for v in row) for row in self.matrix)
        )

    @property
    def matrix(self) -> np.ndarray:
        """J (3, 3) with omega = J @ (vx, vy, wz)."""
        a = np.asarray(self.wheel_angles)
        return np.c_[-np.sin(a), np.cos(a), np.full(3, self.base_radius)] / self.wheel_radius

    def wheel_speeds(
        self, vx: float, vy: float, wz: float
    ) -> tuple[tuple[float, float, float], float]:
        """
        Return (the three wheel speeds [rad/s], scale applied) for a body twist.

        If a wheel would exceed ``max_wheel_speed``, all three are scaled by the same
        factor (< 1, returned), so the base still moves in the commanded direction.
        """
        vx, vy, wz = float(vx), float(vy), float(wz)
        if not (math.isfinite(vx) and math.isfinite(vy) and math.isfinite(wz)):
            raise ValueError(f'twist must be finite, got {[vx, vy, wz]}')
        speeds = [a * vx + b * vy + c * wz for a, b, c in self._rows]
        peak = max(abs(w) for w in speeds)
        scale = 1.0 if peak <= self.max_wheel_speed else self.max_wheel_speed / peak
        return (speeds[0] * scale, speeds[1] * scale, speeds[2] * scale), scale

    def body_twist(self, wheel_speeds) -> np.ndarray:
        """Forward kinematics: (vx, vy, wz) [m/s, m/s, rad/s] from three wheel speeds [rad/s]."""
        return np.linalg.solve(self.matrix, np.asarray(wheel_speeds, dtype=float))
