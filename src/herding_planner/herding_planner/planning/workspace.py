"""
The planar workspace: bounds, polygonal obstacles and the herders' footprint.

Herders are discs of radius ``robot_radius``; a herder position is free when the
disc lies inside the bounds and touches no obstacle (touching counts as free). The
test is exact: the centre lies inside the bounds, outside every obstacle, and at least
the radius from every wall edge (``walls``: the edges of the obstacles' union and of
the bounds). A straight motion is free when its start is and the segment keeps the
radius from every wall edge. The planner's compiled test (compiled_motion.py) is the
same with a margin of 1e-9 relative, so whatever it admits passes this one.

``free`` is the free space as one polygon, for grids and drawings: the bounds shrunk
and the obstacles grown by the radius. Growing a polygon rounds its corners with arcs
whose chords cut inside the circle; GEOS divides an arc into ``round(angle / quantum)``
steps, quantum = pi / (2 quad_segs), so one step spans at most 1.5 quanta, and growing
by ``r / cos(1.5 quantum / 2)`` puts every chord outside the circle: ``free`` lies
inside the exact free space (0.33 mm inside it along straight edges for r = 12 cm), so
anything derived from it (the clearance grid's safe bound) errs on the safe side.
Coordinates in metres in the world frame. Geometry is shapely 2, vectorised over
arrays of points and segments.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Sequence

from herding_planner.caging.points import as_points, non_negative
import numpy as np
from numpy.typing import ArrayLike
import shapely
from shapely.geometry import box, Polygon
from shapely.geometry.base import BaseGeometry

QUAD_SEGS = 16  # segments per quarter circle of a grown corner


@dataclass(frozen=True)
class Workspace:
    bounds: Polygon
    obstacles: tuple[Polygon, ...] = ()
    robot_radius: float = 0.12
    free: BaseGeometry = field(init=False, repr=False, compare=False)
    walls: np.ndarray = field(init=False, repr=False, compare=False)  # (E, 4): x0, y0, x1, y1
    # The boundary rings of bounds minus obstacles, as edges (E, 4), for compiled point tests.
    region_edges: np.ndarray = field(init=False, repr=False, compare=False)
    # Bounds minus obstacles is convex: a straight path between free points is free.
    convex: bool = field(init=False, repr=False, compare=False)
    _region: BaseGeometry = field(init=False, repr=False, compare=False)  # bounds minus obstacles
    _wall_lines: BaseGeometry = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        non_negative(self.robot_radius, 'robot_radius')
        if not self.bounds.is_valid or self.bounds.area <= 0:
            raise ValueError(
                f'workspace bounds are not a valid polygon: {shapely.is_valid_reason(self.bounds)}'
            )
        for i, obstacle in enumerate(self.obstacles):
            if not obstacle.is_valid:
                raise ValueError(
                    f'obstacle {i} is not a valid polygon: {shapely.is_valid_reason(obstacle)}'
                )
        grow = self.robot_radius / math.cos(1.5 * math.pi / (4 * QUAD_SEGS))
        free = self.bounds.buffer(-grow, quad_segs=QUAD_SEGS) if grow else self.bounds
        if self.obstacles:
            free = free.difference(
                shapely.union_all(self.obstacles).buffer(grow, quad_segs=QUAD_SEGS)
            )
        if free.is_empty:
            raise ValueError('the workspace has no free space for a herder of this radius')
        shapely.prepare(free)
        object.__setattr__(self, 'free', free)
        obstacles = shapely.union_all(self.obstacles) if self.obstacles else None
        region = self.bounds.difference(obstacles) if obstacles is not None else self.bounds
        wall_lines = shapely.union_all(
            [self.bounds.boundary] + ([obstacles.boundary] if obstacles else [])
        )
        shapely.prepare(region)
        shapely.prepare(wall_lines)
        object.__setattr__(self, '_region', region)
        object.__setattr__(self, '_wall_lines', wall_lines)
        object.__setattr__(self, 'walls', line_edges(wall_lines))
        object.__setattr__(self, 'region_edges', line_edges(region.boundary))
        object.__setattr__(self, 'convex', bool(shapely.equals(region, region.convex_hull)))

    @classmethod
    def rectangle(
        cls,
        xmin: float,
        ymin: float,
        xmax: float,
        ymax: float,
        obstacles: Sequence[Polygon] = (),
        robot_radius: float = 0.12,
    ) -> 'Workspace':
        if not (xmax > xmin and ymax > ymin):
            raise ValueError(f'empty rectangle [{xmin}, {xmax}] x [{ymin}, {ymax}]')
        return cls(box(xmin, ymin, xmax, ymax), tuple(obstacles), robot_radius)

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) of the bounds [m]."""
        return tuple(self.bounds.bounds)

    @property
    def diameter(self) -> float:
        xmin, ymin, xmax, ymax = self.extent
        return float(np.hypot(xmax - xmin, ymax - ymin))

    def points_free(self, points: ArrayLike, radius: float | None = None) -> np.ndarray:
        """
        Per point.

        May a herder (a disc of ``radius``, default ``robot_radius``) stand there (touching
        an obstacle counts as free)? (bool array)
        """
        pts = as_points(points, 'points')
        if not len(pts):
            return np.zeros(0, bool)
        inside = shapely.intersects_xy(self._region, pts[:, 0], pts[:, 1])
        reach = self.robot_radius if radius is None else radius
        return inside & (shapely.distance(self._wall_lines, shapely.points(pts)) >= reach)

    def segments_free(self, starts: ArrayLike, ends: ArrayLike) -> np.ndarray:
        """Return per segment whether a herder can drive straight from start to end."""
        a = as_points(starts, 'starts')
        b = as_points(ends, 'ends')
        if a.shape != b.shape:
            raise ValueError(f'starts and ends differ in shape: {a.shape} vs {b.shape}')
        if not len(a):
            return np.zeros(0, bool)
        moving = np.any(a != b, axis=1)
        result = self.points_free(a) & self.points_free(b)
        if moving.any():
            result[moving] &= self.lines_free(a[moving], b[moving])
        return result

    def lines_free(self, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
        """Return per segment whether it is inside the free space (start != end, no checks)."""
        lines = shapely.linestrings(np.stack([starts, ends], axis=1))
        return shapely.covers(self._region, lines) & (
            shapely.distance(self._wall_lines, lines) >= self.robot_radius
        )


def line_edges(lines: BaseGeometry) -> np.ndarray:
    """Return the straight edges (E, 4) of a (multi)line geometry: x0, y0, x1, y1 [m]."""
    parts = shapely.get_parts(lines)
    edges = []
    for part in parts:
        xy = shapely.get_coordinates(part)
        if len(xy) > 1:
            edges.append(np.hstack([xy[:-1], xy[1:]]))
    return np.ascontiguousarray(np.vstack(edges)) if edges else np.zeros((0, 4))
