"""
The planner's outgoing messages built from the scheduler's state and the cage monitor's report.

Cage status, RViz markers, waypoints. Positions in the world frame [m].
"""

from __future__ import annotations

import math

from geometry_msgs.msg import Point
from herding_msgs.msg import CageStatus, SheepCage, TeamWaypoints
import numpy as np
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

MARGIN_FOR_GREEN = 0.3  # [m] a cage drawn green has this much margin; red has none


def cage_status(header, step: int, report, herder_names, sheep_names) -> CageStatus:
    status = CageStatus(
        header=header,
        step=step,
        all_caged=report.all_caged,
        min_margin=float(report.min_margin),
        p_max=float(report.p_max),
    )
    for name, cage in zip(sheep_names, report.sheep):
        status.sheep.append(
            SheepCage(
                sheep_name=name,
                caged=cage.caged,
                chain=[herder_names[i] for i in cage.chain],
                chain_width=float(cage.chain_width),
                distance_to_nearest_herder=float(cage.distance),
                margin=float(cage.margin),
                fence_potential=float(cage.fence_potential),
                potential=float(cage.potential),
                reason=cage.reason,
            )
        )
    return status


def team_waypoints(
    header, step: int, herder_names, targets, herding_duration: float, max_speed: float
) -> TeamWaypoints:
    return TeamWaypoints(
        header=header,
        step=step,
        herder_names=list(herder_names),
        targets=[Point(x=float(x), y=float(y)) for x, y in targets],
        herding_duration=float(herding_duration),
        max_speed=float(max_speed),
    )


def cage_markers(header, herding_map, goal, targets, herders, report) -> MarkerArray:
    """
    Return RViz markers: obstacles, the goal, the step's targets and each caging chain.

    A chain is coloured by its margin (green with room to spare, through yellow, to red at
    none).
    """
    out = MarkerArray()

    def strip(ns, idx, points, colour, width=0.03):
        m = Marker(header=header, ns=ns, id=idx, type=Marker.LINE_STRIP, action=Marker.ADD)
        m.scale.x = width
        m.color = ColorRGBA(r=colour[0], g=colour[1], b=colour[2], a=1.0)
        m.points = [Point(x=float(x), y=float(y)) for x, y in points]
        m.pose.orientation.w = 1.0
        out.markers.append(m)

    for i, obstacle in enumerate(herding_map.workspace.obstacles):
        strip('obstacles', i, obstacle.exterior.coords, (0.4, 0.4, 0.4))
    strip('goal', 0, goal.exterior.coords, (0.0, 0.8, 0.0))
    if targets is not None:
        m = Marker(header=header, ns='targets', id=0, type=Marker.SPHERE_LIST, action=Marker.ADD)
        m.scale.x = m.scale.y = m.scale.z = 0.08
        m.color = ColorRGBA(r=0.0, g=0.4, b=1.0, a=0.8)
        m.pose.orientation.w = 1.0
        m.points = [Point(x=float(x), y=float(y)) for x, y in targets]
        out.markers.append(m)
    for k, cage in enumerate(report.sheep):
        if not cage.chain:
            continue
        level = (
            float(np.clip(cage.margin / MARGIN_FOR_GREEN, 0.0, 1.0))
            if math.isfinite(cage.margin)
            else 0.0
        )
        chain = [herders[i] for i in cage.chain] + [herders[cage.chain[0]]]
        strip('cage', k, chain, (min(1.0, 2 * (1 - level)), min(1.0, 2 * level), 0.0), 0.02)
    return out
