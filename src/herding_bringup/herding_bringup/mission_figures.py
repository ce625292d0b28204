"""
Figures from a mission log (no ROS).

The paper's Figs. 10-13 (map, trajectories, cage snapshots, the team centroid's path) and Fig. 14
(P_max over time), drawn from the positions safety is judged on (the ground truth in a simulation).
"""

from __future__ import annotations

import pathlib

import matplotlib

matplotlib.use('Agg')  # files only: runs headless
from herding_bringup.mission_log import MissionLog  # noqa: E402, I100
from herding_planner.caging.potential import p_max as p_max_of  # noqa: E402
from herding_planner.planning.maps import HerdingMap  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _seen(log: MissionLog):
    """(herders, sheep, times) of the records in which every subject is known."""
    herders, sheep = log.judged_positions()
    seen = ~np.isnan(herders).any(axis=(1, 2)) & ~np.isnan(sheep).any(axis=(1, 2))
    return herders[seen], sheep[seen], log.times[seen]


def trajectory_figure(
    log: MissionLog, herding_map: HerdingMap, path: pathlib.Path, snapshots: int = 6
) -> None:
    fig, ax = plt.subplots(figsize=(9, 6))
    xmin, ymin, xmax, ymax = herding_map.workspace.extent
    ax.plot(*herding_map.workspace.bounds.exterior.xy, color='black', lw=1)
    for obstacle in herding_map.workspace.obstacles:
        ax.fill(*obstacle.exterior.xy, color='0.55')
    ax.fill(*herding_map.goal.exterior.xy, color='tab:green', alpha=0.2, label='goal region')
    herders, sheep, times = _seen(log)
    for i in range(herders.shape[1]):
        ax.plot(
            herders[:, i, 0],
            herders[:, i, 1],
            color='tab:blue',
            lw=0.8,
            alpha=0.7,
            label='herders' if i == 0 else None,
        )
    for j in range(sheep.shape[1]):
        ax.plot(
            sheep[:, j, 0],
            sheep[:, j, 1],
            color='tab:red',
            lw=1.2,
            label='sheep' if j == 0 else None,
        )
    # A herder that failed (an injected fault) leaves the team: not in the centroid or the
    # cage snapshots after that.
    names = list(log.meta['herders'])
    in_team = np.ones(herders.shape[:2], dtype=bool)
    for fault in log.faults:
        if fault.get('subject') in names:
            in_team[times >= fault['t'], names.index(fault['subject'])] = False
    centroid = np.array([h[m].mean(axis=0) for h, m in zip(herders, in_team)]).reshape(-1, 2)
    ax.plot(centroid[:, 0], centroid[:, 1], 'k--', lw=1.0, label='team centroid')
    if len(times):
        for k, index in enumerate(np.linspace(0, len(times) - 1, snapshots).astype(int)):
            c = herders[index][in_team[index]]
            centre = c.mean(axis=0)
            order = np.argsort(np.arctan2(c[:, 1] - centre[1], c[:, 0] - centre[0]))
            ring = np.vstack([c[order], c[order[:1]]])
            ax.plot(
                ring[:, 0],
                ring[:, 1],
                color='tab:purple',
                lw=0.8,
                alpha=0.6,
                label='cage snapshots' if k == 0 else None,
            )
            ax.scatter(c[:, 0], c[:, 1], s=25, color='tab:blue', zorder=3)
            ax.scatter(
                sheep[index, :, 0], sheep[index, :, 1], s=25, color='tab:red', marker='s', zorder=3
            )
            ax.annotate(f'{times[index]:.0f} s', centre, fontsize=7, ha='center')
    for k, fault in enumerate(f for f in log.faults if f.get('subject') in names):
        i = names.index(fault['subject'])
        at = (
            herders[min(np.searchsorted(times, fault['t']), len(times) - 1), i]
            if len(times)
            else None
        )
        if at is not None:
            ax.scatter(
                *at,
                s=120,
                marker='x',
                color='black',
                zorder=4,
                label='failed herder' if k == 0 else None,
            )
            ax.annotate(
                f'{fault["subject"]} fails, {fault["t"]:.0f} s',
                at,
                fontsize=7,
                xytext=(4, -10),
                textcoords='offset points',
            )
    ax.set_xlim(xmin - 0.1, xmax + 0.1)
    ax.set_ylim(ymin - 0.1, ymax + 0.1)
    ax.set_aspect('equal')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.set_title(f'{log.meta["map"]}: {herders.shape[1]} herders, {sheep.shape[1]} sheep')
    ax.legend(loc='upper left', fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def p_max_figure(log: MissionLog, path: pathlib.Path) -> None:
    herders, sheep, times = _seen(log)
    values = [p_max_of(h, s) for h, s in zip(herders, sheep)]
    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.plot(times, values, color='tab:red', lw=1)
    ax.set_xlabel('simulated time [s]')
    ax.set_ylabel('P_max')
    ax.set_title('P_max over the mission (paper Fig. 14)')
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
