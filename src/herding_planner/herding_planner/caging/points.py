"""
Validation of point arrays at the boundary of the caging library.

Every public function of the library takes herder and sheep positions as array-likes
of shape (k, 2) in metres (world frame, x/y). Bad input raises ``ValueError`` naming
the argument and the problem, instead of a numpy error deep inside.
"""

from __future__ import annotations

import numpy as np


def as_points(values, name: str) -> np.ndarray:
    """``values`` as a float (k, 2) array; ValueError if it is not finite and k x 2."""
    if (
        isinstance(values, np.ndarray)
        and values.dtype == np.float64
        and values.ndim == 2
        and values.shape[1] == 2
        and np.isfinite(values).all()
    ):
        return values  # the common case, on the planner's hot path
    try:
        points = np.asarray(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f'{name}: not an array of numbers ({exc})') from None
    if points.ndim == 1 and points.size == 0:
        points = points.reshape(0, 2)
    if points.ndim != 2 or points.shape[1] != 2:
        raise ValueError(f'{name}: expected shape (k, 2), got {points.shape}')
    if not np.isfinite(points).all():
        bad = np.flatnonzero(~np.isfinite(points).all(axis=1))
        raise ValueError(f'{name}: rows {bad.tolist()} are not finite (NaN or inf)')
    return points


def as_point(values, name: str) -> np.ndarray:
    """``values`` as a finite float (2,) array."""
    points = as_points(np.reshape(np.asarray(values, dtype=float), (1, -1)), name)
    return points[0]


def positive(value: float, name: str) -> float:
    """``value`` as a float; ValueError unless it is finite and > 0."""
    value = float(value)
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f'{name} must be a finite number > 0, got {value}')
    return value


def non_negative(value: float, name: str) -> float:
    value = float(value)
    if not np.isfinite(value) or value < 0:
        raise ValueError(f'{name} must be a finite number >= 0, got {value}')
    return value
