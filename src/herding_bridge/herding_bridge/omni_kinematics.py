"""Inverse and forward kinematics of a three-wheel omnidirectional ("kiwi") base.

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

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class OmniBase:
    wheel_angles: tuple[float, float, float] = (math.pi / 2, 7 * math.pi / 6, 11 * math.pi / 6)  # [rad]
    wheel_radius: float = 0.03     # [m]
    base_radius: float = 0.10      # centre to wheel contact [m]
    max_wheel_speed: float = 20.0  # [rad/s]

    def __post_init__(self):
        angles = tuple(float(a) for a in self.wheel_angles)
        if len(angles) != 3 or not all(math.isfinite(a) for a in angles):
            raise ValueError(f"wheel_angles must be three finite angles [rad], got {self.wheel_angles!r}")
        object.__setattr__(self, "wheel_angles", angles)
        for name in ("wheel_radius", "base_radius", "max_wheel_speed"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive number, got {value!r}")
        if abs(np.linalg.det(self.matrix)) < 1e-9:
            raise ValueError(f"wheel_angles {angles} do not span the plane (two wheels parallel?)")

    @property
    def matrix(self) -> np.ndarray:
        """J (3, 3) with omega = J @ (vx, vy, wz)."""
        a = np.asarray(self.wheel_angles)
        return np.c_[-np.sin(a), np.cos(a), np.full(3, self.base_radius)] / self.wheel_radius

    def wheel_speeds(self, vx: float, vy: float, wz: float) -> tuple[np.ndarray, float]:
        """(wheel speeds (3,) [rad/s], scale applied) for a body twist.

        If a wheel would exceed ``max_wheel_speed``, all three are scaled by the same
        factor (< 1, returned), so the base still moves in the commanded direction.
        """
        twist = np.array([vx, vy, wz], dtype=float)
        if not np.isfinite(twist).all():
            raise ValueError(f"twist must be finite, got {twist.tolist()}")
        speeds = self.matrix @ twist
        peak = float(np.max(np.abs(speeds)))
        scale = 1.0 if peak <= self.max_wheel_speed else self.max_wheel_speed / peak
        return speeds * scale, scale

    def body_twist(self, wheel_speeds) -> np.ndarray:
        """Forward kinematics: (vx, vy, wz) [m/s, m/s, rad/s] from three wheel speeds [rad/s]."""
        return np.linalg.solve(self.matrix, np.asarray(wheel_speeds, dtype=float))
