"""The planar workspace: bounds, polygonal obstacles and the herders' footprint.

Herders are discs of radius ``robot_radius``; a herder position is free when the
disc lies inside the bounds and touches no obstacle, i.e. when the centre lies in
the bounds shrunk by the radius minus the obstacles grown by it. Growing a polygon
rounds its corners with polygonal arcs whose corners lie on the circle, so the chords
between them cut inside it: the grown shape would let a centre come closer than the
radius (0.15 mm for a 12 cm robot at obstacle corners). GEOS divides an arc into
``round(angle / quantum)`` equal steps, quantum = pi / (2 quad_segs), so one step spans
at most 1.5 quanta; polygons are therefore grown by ``r / cos(1.5 quantum / 2)``, which
puts every chord outside the circle of radius r: the free-space test is conservative,
never closer than the radius, and straight edges keep 0.33 mm extra. Straight motions
are checked by sweeping the disc along the segment. Coordinates in metres in the
world frame. Geometry is shapely 2, vectorised over arrays of points and segments.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import shapely
from numpy.typing import ArrayLike
from shapely.geometry import Polygon, box
from shapely.geometry.base import BaseGeometry

from herding_planner.caging.points import as_points, non_negative

QUAD_SEGS = 16     # segments per quarter circle of a grown corner


@dataclass(frozen=True)
class Workspace:
    bounds: Polygon
    obstacles: tuple[Polygon, ...] = ()
    robot_radius: float = 0.12
    free: BaseGeometry = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        non_negative(self.robot_radius, "robot_radius")
        if not self.bounds.is_valid or self.bounds.area <= 0:
            raise ValueError(f"workspace bounds are not a valid polygon: {shapely.is_valid_reason(self.bounds)}")
        for i, obstacle in enumerate(self.obstacles):
            if not obstacle.is_valid:
                raise ValueError(f"obstacle {i} is not a valid polygon: {shapely.is_valid_reason(obstacle)}")
        grow = self.robot_radius / math.cos(1.5 * math.pi / (4 * QUAD_SEGS))
        free = self.bounds.buffer(-grow, quad_segs=QUAD_SEGS) if grow else self.bounds
        if self.obstacles:
            free = free.difference(shapely.union_all(self.obstacles).buffer(grow, quad_segs=QUAD_SEGS))
        if free.is_empty:
            raise ValueError("the workspace has no free space for a herder of this radius")
        shapely.prepare(free)
        object.__setattr__(self, "free", free)

    @classmethod
    def rectangle(cls, xmin: float, ymin: float, xmax: float, ymax: float,
                  obstacles: Sequence[Polygon] = (), robot_radius: float = 0.12) -> "Workspace":
        if not (xmax > xmin and ymax > ymin):
            raise ValueError(f"empty rectangle [{xmin}, {xmax}] x [{ymin}, {ymax}]")
        return cls(box(xmin, ymin, xmax, ymax), tuple(obstacles), robot_radius)

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) of the bounds [m]."""
        return tuple(self.bounds.bounds)

    @property
    def diameter(self) -> float:
        xmin, ymin, xmax, ymax = self.extent
        return float(np.hypot(xmax - xmin, ymax - ymin))

    def points_free(self, points: ArrayLike) -> np.ndarray:
        """Per point: may a herder stand there (touching an obstacle counts as free)? (bool array)"""
        pts = as_points(points, "points")
        return shapely.intersects_xy(self.free, pts[:, 0], pts[:, 1]) if len(pts) else np.zeros(0, bool)

    def segments_free(self, starts: ArrayLike, ends: ArrayLike) -> np.ndarray:
        """Per segment: can a herder drive straight from start to end? (bool array)"""
        a = as_points(starts, "starts")
        b = as_points(ends, "ends")
        if a.shape != b.shape:
            raise ValueError(f"starts and ends differ in shape: {a.shape} vs {b.shape}")
        if not len(a):
            return np.zeros(0, bool)
        moving = np.any(a != b, axis=1)
        result = self.points_free(a) & self.points_free(b)
        if moving.any():
            result[moving] &= self.lines_free(a[moving], b[moving])
        return result

    def lines_free(self, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
        """Per segment (float (k, 2) arrays, start != end, no checks): inside the free space?"""
        return shapely.covers(self.free, shapely.linestrings(np.stack([starts, ends], axis=1)))
