"""
Herding maps: the workspace, its obstacles and the goal region, from files.

Map file format (YAML; lengths in metres, world frame, z up)::

    name: lab_narrow_passage           # optional; defaults to the file's stem
    description: free text              # optional
    bounds: [xmin, ymin, xmax, ymax]    # or a polygon: [[x, y], [x, y], ...]
    robot_radius: 0.12                  # herder footprint radius [m]
    obstacles:                          # optional; each a polygon ...
      - [[x, y], [x, y], [x, y]]
      - [xmin, ymin, xmax, ymax]        # ... or a rectangle ...
      - exterior: [[x, y], ...]         # ... or a polygon with holes
        holes: [[[x, y], ...]]
    goal: [xmin, ymin, xmax, ymax]      # or a polygon: [[x, y], ...]
    start:                              # optional: a default scenario
      herders: [[x, y], ...]
      sheep: [[x, y], ...]

Polygons must be simple (not self-intersecting) with at least three corners. The
goal must lie inside the bounds and must not be covered by obstacles. A file that
breaks a rule raises :class:`MapError` naming the file, the field and the problem.

:func:`load_benchmark_environment` reads the polygons of the paper's own simulation
environments (``shared/envs/*.json``, in that implementation's world units).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
import json
import os
import pathlib
import warnings

from herding_planner.planning.workspace import Workspace
import numpy as np
from numpy.typing import ArrayLike
import shapely
from shapely.geometry import box, Point, Polygon
import yaml


class MapError(ValueError):
    """A map file that cannot be used, with the reason."""


@dataclass(frozen=True)
class HerdingMap:
    name: str
    workspace: Workspace
    goal: Polygon
    description: str = ''
    start_herders: np.ndarray | None = None  # (n, 2) [m], if the file gives a scenario
    start_sheep: np.ndarray | None = None  # (m, 2) [m]

    def contains_goal(self, points: ArrayLike) -> np.ndarray:
        """Return per point whether it is inside the goal region (its boundary included)."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        return shapely.intersects_xy(self.goal, pts[:, 0], pts[:, 1])


def _polygon(value, where: str) -> Polygon:
    try:
        if isinstance(value, dict):
            unknown = set(value) - {'exterior', 'holes'}
            if unknown:
                raise MapError(f'{where}: unknown keys {sorted(unknown)}')
            polygon = Polygon(
                np.asarray(value['exterior'], dtype=float),
                [np.asarray(h, dtype=float) for h in value.get('holes', [])],
            )
        else:
            coords = np.asarray(value, dtype=float)
            if coords.shape == (4,):
                polygon = box(*coords)
                if coords[2] <= coords[0] or coords[3] <= coords[1]:
                    raise MapError(
                        f'{where}: rectangle [xmin, ymin, xmax, ymax] is empty: {coords.tolist()}'
                    )
            else:
                if coords.ndim != 2 or coords.shape[1] != 2 or len(coords) < 3:
                    raise MapError(
                        f'{where}: expected [[x, y], ...] with at least 3 corners '
                        f'or [xmin, ymin, xmax, ymax], got shape {coords.shape}'
                    )
                polygon = Polygon(coords)
    except MapError:
        raise
    except (KeyError, TypeError, ValueError) as exc:
        raise MapError(f'{where}: not a polygon ({exc})') from None
    if not np.all(np.isfinite(np.asarray(polygon.exterior.coords))):
        raise MapError(f'{where}: coordinates must be finite numbers')
    if not polygon.is_valid:
        raise MapError(
            f'{where}: invalid polygon ({shapely.is_valid_reason(polygon)}); '
            'is it self-intersecting?'
        )
    if polygon.area <= 0:
        raise MapError(f'{where}: polygon has no area')
    return polygon


def _points(value, where: str) -> np.ndarray:
    points = np.asarray(value, dtype=float)
    if points.ndim != 2 or points.shape[1] != 2 or not np.all(np.isfinite(points)):
        raise MapError(f'{where}: expected a list of finite [x, y] points')
    return points


def build_map(data: dict, name: str, source: str = 'map') -> HerdingMap:
    """Return a HerdingMap from the parsed contents of a map file (see the module docstring)."""
    if not isinstance(data, dict):
        raise MapError(f'{source}: expected a mapping at the top level')
    known = {'name', 'description', 'bounds', 'robot_radius', 'obstacles', 'goal', 'start'}
    unknown = set(data) - known
    if unknown:
        raise MapError(f'{source}: unknown keys {sorted(unknown)} (known: {sorted(known)})')
    for key in ('bounds', 'goal'):
        if key not in data:
            raise MapError(f"{source}: missing '{key}'")
    bounds = _polygon(data['bounds'], f'{source}: bounds')
    obstacles = tuple(
        _polygon(o, f'{source}: obstacles[{i}]') for i, o in enumerate(data.get('obstacles') or [])
    )
    radius = data.get('robot_radius', 0.12)
    if not isinstance(radius, (int, float)) or not np.isfinite(radius) or radius < 0:
        raise MapError(f'{source}: robot_radius must be a number >= 0, got {radius!r}')
    goal = _polygon(data['goal'], f'{source}: goal')
    if not bounds.contains(goal):
        raise MapError(f'{source}: goal is not inside the bounds')
    try:
        workspace = Workspace(bounds, obstacles, float(radius))
    except ValueError as exc:
        raise MapError(f'{source}: {exc}') from None
    if goal.intersection(workspace.free).area <= 0:
        raise MapError(
            f'{source}: goal is covered by obstacles (no free space for a herder in it)'
        )
    herders = sheep = None
    if 'start' in data:
        start = data['start']
        if not isinstance(start, dict) or set(start) - {'herders', 'sheep'}:
            raise MapError(f"{source}: start must be a mapping with 'herders' and 'sheep'")
        herders = _points(start.get('herders', []), f'{source}: start.herders')
        sheep = _points(start.get('sheep', []), f'{source}: start.sheep')
        free = workspace.points_free(herders)
        if not free.all():
            raise MapError(
                f'{source}: start.herders {np.flatnonzero(~free).tolist()} are not in free space'
            )
    return HerdingMap(
        str(data.get('name', name)),
        workspace,
        goal,
        str(data.get('description', '')),
        herders,
        sheep,
    )


def load_map(path: str | os.PathLike) -> HerdingMap:
    """Read a YAML map file."""
    path = pathlib.Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise MapError(f'{path}: cannot read ({exc.strerror})') from None
    except yaml.YAMLError as exc:
        raise MapError(f'{path}: not valid YAML ({exc})') from None
    return build_map(data, path.stem, str(path))


def shipped_maps_directory() -> pathlib.Path:
    """share/herding_planner/maps of the installed package (or the source tree's maps/)."""
    try:
        from ament_index_python.packages import get_package_share_directory, PackageNotFoundError

        try:
            return pathlib.Path(get_package_share_directory('herding_planner')) / 'maps'
        except PackageNotFoundError:
            pass
    except ImportError:  # used without ROS: fall back to the source tree
        pass
    return pathlib.Path(__file__).resolve().parents[1] / 'maps'


def shipped_map(name: str) -> HerdingMap:
    """One of the maps shipped with the package, by name (e.g. 'lab_narrow_passage')."""
    path = shipped_maps_directory() / f'{name}.yaml'
    if not path.is_file():
        available = sorted(p.stem for p in shipped_maps_directory().glob('*.yaml'))
        raise MapError(f"no shipped map '{name}' (available: {', '.join(available)})")
    return load_map(path)


# ------------------------------------------------------------------ benchmark environments

BENCHMARK_ROBOT_RADIUS = 0.28  # the authors' 0.5 x 0.25 box robots, as a disc around the box


class MapRepairWarning(UserWarning):
    """A benchmark environment's obstacle outline was repaired on loading."""


def covered_region(outline: ArrayLike) -> list[Polygon]:
    """
    Return the region a self-touching or self-crossing obstacle outline encloses.

    As simple polygons: every bounded face of the noded outline. That contains every point inside
    the outline under any fill rule (even-odd or non-zero winding), so a repair never
    shrinks an obstacle; ``buffer(0)`` would drop half of a bow-tie. Faces that touch at a
    point stay separate polygons.
    """
    ring = np.asarray(outline, dtype=float)
    lines = shapely.unary_union(
        shapely.LineString(np.vstack([ring, ring[:1]]))
    )  # noded at every crossing
    faces = shapely.unary_union(list(shapely.polygonize([lines]).geoms))
    return [g for g in getattr(faces, 'geoms', [faces]) if g.area > 0]


def _repaired_obstacles(outlines, source: str) -> list:
    obstacles = []
    for i, outline in enumerate(outlines):
        if len(outline) >= 3 and Polygon(outline).is_valid:
            obstacles.append(outline)
            continue
        parts = covered_region(outline)
        reason = (
            shapely.is_valid_reason(Polygon(outline))
            if len(outline) >= 3
            else 'fewer than 3 corners'
        )
        warnings.warn(
            MapRepairWarning(
                f'{source}: obstacle {i} has an invalid outline ({reason}); repaired into '
                f'{len(parts)} simple '
                f'polygon(s) covering every point inside it (area {Polygon(outline).area:.3g} -> '
                f'{sum(p.area for p in parts):.3g})'
            ),
            stacklevel=3,
        )
        obstacles += [list(p.exterior.coords)[:-1] for p in parts]
    return obstacles


def load_benchmark_environment(
    path: str | os.PathLike,
    goal: ArrayLike | None = None,
    robot_radius: float = BENCHMARK_ROBOT_RADIUS,
) -> HerdingMap:
    """
    Return an environment of the paper's own implementation (``shared/envs/*.json``).

    The free interior is the walls' inner box; the obstacles are ``obstacles_inner_filled``
    (holes inside obstacles are unreachable). ``goal`` is an [x1, y1, x2, y2] rectangle,
    by default the file's first statistics-mode goal. Units are that implementation's.
    Some of those files have outlines that touch or cross themselves: they are repaired
    (:func:`covered_region`) with a :class:`MapRepairWarning` naming the obstacle and the
    repair. Our own YAML maps stay strict.
    """
    path = pathlib.Path(path)
    try:
        data = json.loads(path.read_text())
        xmin, ymin, xmax, ymax = data['boundary_walls']['inner_bbox']
        obstacles = [o['exterior'] for o in data['obstacles_inner_filled']]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise MapError(f'{path}: not a benchmark environment file ({exc})') from None
    if goal is None:
        goals = (data.get('code_defaults') or {}).get('goal_regions_stat_mode_goalsEdit') or []
        if not goals:
            raise MapError(f'{path}: the file names no goal; pass one')
        goal = goals[0]
    return build_map(
        {
            'bounds': [xmin, ymin, xmax, ymax],
            'obstacles': _repaired_obstacles(obstacles, str(path)),
            'robot_radius': robot_radius,
            'goal': np.asarray(goal, dtype=float).tolist(),
        },
        path.stem,
        str(path),
    )


def map_from_spec(spec: str) -> HerdingMap:
    """
    Return a map given by a node parameter or a command-line option.

    A YAML file path, or the name of a shipped map.
    """
    spec = str(spec).strip()
    if not spec:
        raise MapError("no map given: pass a shipped map's name or a YAML file")
    if spec.endswith(('.yaml', '.yml')) or '/' in spec:
        return load_map(spec)
    return shipped_map(spec)


def with_goal(herding_map: HerdingMap, goal: ArrayLike) -> HerdingMap:
    """
    Return the map with another goal region: [xmin, ymin, xmax, ymax] or [[x, y], ...].

    The same rules as in a map file: a simple polygon inside the bounds, not covered by
    obstacles. Raises :class:`MapError` naming the problem.
    """
    polygon = _polygon(goal, 'goal')
    if not herding_map.workspace.bounds.contains(polygon):
        raise MapError("goal is not inside the map's bounds")
    if polygon.intersection(herding_map.workspace.free).area <= 0:
        raise MapError('goal is covered by obstacles (no free space for a herder in it)')
    return replace(herding_map, goal=polygon)


def with_robot_obstacles(herding_map: HerdingMap, positions: ArrayLike) -> HerdingMap:
    """
    Return the map with a disc of the robot radius at each position (n, 2) [m] as an obstacle.

    Robots that stand still and are not part of the team (a failed herder left behind), so the
    planner keeps the others clear of them.
    """
    positions = np.asarray(positions, dtype=float).reshape(-1, 2)
    if not len(positions):
        return herding_map
    ws = herding_map.workspace
    # A little under the radius: robots that touch (the world keeps them 2 radii apart)
    # must not count as a start in collision.
    discs = tuple(Point(x, y).buffer(0.95 * ws.robot_radius, 16) for x, y in positions)
    return replace(
        herding_map, workspace=Workspace(ws.bounds, ws.obstacles + discs, ws.robot_radius)
    )
