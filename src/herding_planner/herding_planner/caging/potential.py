"""
The sheep's potential field (paper section 3.1, eq. 5).

A potential p_c(x) = p_d(d_c(x)) depends only on the distance d_c(x) from x to the
nearest herder and strictly decreases with it. Any strictly decreasing function of
distance can be plugged in as a :class:`DistancePotential`; the default is the
paper's p = 0.1 ** d (d in metres).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Protocol

from herding_planner.caging.points import as_points, positive
import numpy as np
from numpy.typing import ArrayLike


class DistancePotential(Protocol):
    """p_d: distance [m] -> potential, strictly decreasing, vectorised over arrays."""

    def __call__(self, distance): ...


@dataclass(frozen=True)
class ExponentialPotential:
    """p_d(d) = base ** d, strictly decreasing for 0 < base < 1 (the paper: base 0.1)."""

    base: float = 0.1

    def __post_init__(self):
        if not 0.0 < self.base < 1.0:
            raise ValueError(f'ExponentialPotential base must be in (0, 1), got {self.base}')

    def __call__(self, distance):
        return np.power(self.base, distance)

    def of_floats(self, distances: list[float]) -> list[float]:
        """Return the same for a short list of floats, without numpy's per-call overhead."""
        base = self.base
        return [base**d for d in distances]


@dataclass(frozen=True)
class InverseDistancePotential:
    """p_d(d) = 1 / (d + offset): another strictly decreasing choice (offset > 0 avoids d = 0)."""

    offset: float = 0.1

    def __post_init__(self):
        positive(self.offset, 'InverseDistancePotential offset')

    def __call__(self, distance):
        return 1.0 / (np.asarray(distance, dtype=float) + self.offset)


def checked_potential(function: Callable) -> DistancePotential:
    """Return a user's potential, after a spot check that it strictly decreases on [0, 10] m."""
    probe = np.linspace(0.0, 10.0, 41)
    values = np.array([float(function(d)) for d in probe])
    if not np.all(np.isfinite(values)) or not np.all(np.diff(values) < 0):
        raise ValueError('a potential must be finite and strictly decreasing with distance')
    return function


DEFAULT_POTENTIAL = ExponentialPotential()


def nearest_herder_distance(herders: ArrayLike, points: ArrayLike) -> np.ndarray:
    """d_c(x) for every row x of ``points``: distance to the nearest herder [m]."""
    herders = as_points(herders, 'herders')
    points = as_points(points, 'points')
    if len(herders) == 0:
        raise ValueError('herders: at least one herder is needed for a distance')
    diff = points[:, None, :] - herders[None, :, :]
    return np.sqrt(np.min(np.einsum('ijk,ijk->ij', diff, diff), axis=1))


def sheep_potentials(
    herders: ArrayLike, sheep: ArrayLike, potential: DistancePotential = DEFAULT_POTENTIAL
) -> np.ndarray:
    """p_c(y) of every sheep."""
    return np.asarray(potential(nearest_herder_distance(herders, sheep)), dtype=float)


def p_max(
    herders: ArrayLike, sheep: ArrayLike, potential: DistancePotential = DEFAULT_POTENTIAL
) -> float:
    """
    Return the paper's P_max: the largest potential any sheep feels from any herder.

    As p_d decreases with distance this is p_d of the smallest sheep-herder distance.
    """
    potentials = sheep_potentials(herders, sheep, potential)
    if potentials.size == 0:
        raise ValueError('sheep: P_max needs at least one sheep')
    return float(potentials.max())
