"""
Start positions for a simulated mission when the user gives none (no ROS).

The sheep stand in a tight cluster (``spacing`` apart) around the map's start sheep
(or the map's centre); the herders stand on a regular polygon of radius
``ring_radius`` around them -- a cage, so the mission starts as the paper's lab runs
do, with the flock surrounded. Names follow ``herder_<i>`` and ``sheep_<i>``.
"""

from __future__ import annotations

import math

from herding_planner.planning.maps import HerdingMap
import numpy as np


def default_names(n_herders: int, n_sheep: int) -> tuple[list[str], list[str]]:
    return [f'herder_{i}' for i in range(n_herders)], [f'sheep_{i}' for i in range(n_sheep)]


def default_start(
    herding_map: HerdingMap,
    n_herders: int,
    n_sheep: int,
    ring_radius: float = 0.75,
    spacing: float = 0.3,
) -> tuple[np.ndarray, np.ndarray]:
    """(herders (n, 2), sheep (m, 2)) [m]."""
    if n_herders < 3:
        raise ValueError(f'a cage needs at least 3 herders, got {n_herders}')
    if n_sheep < 1:
        raise ValueError(f'a mission needs at least one sheep, got {n_sheep}')
    if herding_map.start_sheep is not None and len(herding_map.start_sheep):
        centre = herding_map.start_sheep.mean(axis=0)
    else:
        centre = np.asarray(herding_map.workspace.bounds.centroid.coords[0])
    if n_sheep == 1:
        sheep = centre[None, :].copy()
    else:  # on a small circle, neighbours ``spacing`` apart
        r = spacing / (2 * math.sin(math.pi / n_sheep))
        a = 2 * math.pi * np.arange(n_sheep) / n_sheep + math.pi / 2
        sheep = centre + r * np.c_[np.cos(a), np.sin(a)]
    a = 2 * math.pi * np.arange(n_herders) / n_herders
    herders = centre + ring_radius * np.c_[np.cos(a), np.sin(a)]
    return herders, sheep
