"""
Planning attempts on disk, one JSON line each (no ROS).

So a mission's planner decisions replay offline.

The planner node (parameter ``planning_log``) and ``offline_mission --planning-log`` append
one line per attempt that returned: the map it planned on (bounds, obstacles with the
discs of failed herders left behind, robot radius, goal), the request (herders, sheep,
the fixed herders), the planner's configuration with its seed, and what the attempt found
(success, reason, steps, tree size and a digest of the path). With a node budget
(``planning_node_budget``, the simulation's default) an attempt depends on nothing else,
so :meth:`PlanningAttempt.run` gives the identical path on any machine; so does any attempt
that ended before its time limit. One that timed out is replayed for as long again.

Numbers are written as Python's shortest round-trip decimals, so every coordinate reads
back bit for bit. Metres, seconds; the map in the world frame.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
import hashlib
import json
import os
import pathlib

from herding_planner.caging.potential import ExponentialPotential
from herding_planner.planning.maps import HerdingMap
from herding_planner.planning.planner_config import PlannerConfig, PlanResult
from herding_planner.planning.rrt_caging_planner import CagingPlanner
from herding_planner.planning.workspace import Workspace
import numpy as np
from shapely.geometry import Polygon

FORMAT = 'herding_planning/1'


class PlanningLogError(ValueError):
    """A line of a planning log that cannot be read; the message says where and why."""


@dataclass(frozen=True)
class PlanningAttempt:
    """One planning attempt: what was asked, and (once it returned) a summary of the answer."""

    herding_map: HerdingMap
    config: PlannerConfig
    herders: np.ndarray  # (n, 2) the team's measured positions [m]
    sheep: np.ndarray  # (m, 2) [m]
    fixed: np.ndarray | None = None  # (n,) booleans: failed herders standing in the cage
    time: float = 0.0  # mission time of the request [s]
    result: dict | None = None  # result_summary() of what the attempt returned

    @property
    def replays_exactly(self) -> bool:
        """
        Get whether it returned, and not because its time ran out.

        It found a path, or its node budget or its search ended: a replay must then decide
        the same, to the bit.
        """
        r = self.result
        return r is not None and not (
            not r['success']
            and r['reason'].startswith('time out')
            and r['tree_size'] < self.config.max_nodes
        )

    def run(self) -> PlanResult:
        """Run the attempt here (fixed herders released first, as the running system asks)."""
        planner = CagingPlanner(self.herding_map, self.config)
        return planner.plan(self.herders, self.sheep, self.fixed, release_fixed=True)


def path_digest(result: PlanResult) -> str:
    """Return a short hash of the path's configurations: equal digests, the same path."""
    configurations = np.ascontiguousarray(result.configurations, dtype=np.float64)
    return hashlib.sha256(configurations.tobytes()).hexdigest()[:16]


def result_summary(result: PlanResult) -> dict:
    return {
        'success': bool(result.success),
        'partial': bool(result.partial),
        'reason': result.reason,
        'steps': result.steps,
        'tree_size': int(result.tree_size),
        'iterations': int(result.iterations),
        'planning_time': float(result.planning_time),
        'path': path_digest(result),
    }


def same_decision(summary: dict, result: PlanResult) -> bool:
    """
    Return whether the replayed ``result`` decides as the logged attempt did.

    The same verdict, the same path and a tree of the same size (two failures differ by how far
    they searched).
    """
    return (
        summary['success'] == result.success
        and summary['path'] == path_digest(result)
        and summary['tree_size'] == result.tree_size
    )


def append(path: str | os.PathLike, attempt: PlanningAttempt) -> None:
    """Add one attempt to the log file at ``path`` (created with its directory)."""
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open('a', encoding='utf-8') as log:
        log.write(json.dumps(_attempt_data(attempt)) + '\n')


def read(path: str | os.PathLike) -> list[PlanningAttempt]:
    """Every attempt in the log at ``path``, in order; PlanningLogError names a bad line."""
    attempts = []
    with pathlib.Path(path).open(encoding='utf-8') as log:
        for number, line in enumerate(log, 1):
            if not line.strip():
                continue
            try:
                attempts.append(_attempt(json.loads(line)))
            except (ValueError, KeyError, TypeError) as exc:
                raise PlanningLogError(
                    f'{path}:{number}: not a planning attempt ({exc})'
                ) from None
    return attempts


def _polygon_data(polygon: Polygon) -> dict:
    return {
        'exterior': np.asarray(polygon.exterior.coords).tolist(),
        'holes': [np.asarray(ring.coords).tolist() for ring in polygon.interiors],
    }


def _polygon(data: dict) -> Polygon:
    return Polygon(data['exterior'], data.get('holes', []))


def _attempt_data(attempt: PlanningAttempt) -> dict:
    config = dataclasses.asdict(attempt.config)
    config.pop('potential')
    if not isinstance(attempt.config.potential, ExponentialPotential):
        raise ValueError(
            f'only exponential potentials can be logged, got {attempt.config.potential!r}'
        )
    ws = attempt.herding_map.workspace
    return {
        'format': FORMAT,
        'time': float(attempt.time),
        'map': {
            'name': attempt.herding_map.name,
            'bounds': _polygon_data(ws.bounds),
            'obstacles': [_polygon_data(o) for o in ws.obstacles],
            'robot_radius': ws.robot_radius,
            'goal': _polygon_data(attempt.herding_map.goal),
        },
        'config': config,
        'potential_base': attempt.config.potential.base,
        'herders': np.asarray(attempt.herders, dtype=float).tolist(),
        'sheep': np.asarray(attempt.sheep, dtype=float).tolist(),
        'fixed': None if attempt.fixed is None else np.asarray(attempt.fixed, dtype=bool).tolist(),
        'result': attempt.result,
    }


def _attempt(data: dict) -> PlanningAttempt:
    if data.get('format') != FORMAT:
        raise ValueError(f'format {data.get("format")!r}, expected {FORMAT!r}')
    m = data['map']
    workspace = Workspace(
        _polygon(m['bounds']), tuple(_polygon(o) for o in m['obstacles']), float(m['robot_radius'])
    )
    herding_map = HerdingMap(str(m['name']), workspace, _polygon(m['goal']))
    config = PlannerConfig(
        **data['config'], potential=ExponentialPotential(float(data['potential_base']))
    )
    fixed = None if data['fixed'] is None else np.asarray(data['fixed'], dtype=bool)
    return PlanningAttempt(
        herding_map,
        config,
        np.asarray(data['herders'], dtype=float).reshape(-1, 2),
        np.asarray(data['sheep'], dtype=float).reshape(-1, 2),
        fixed,
        float(data['time']),
        data.get('result'),
    )


class PlanningLogWriter:
    """
    The log a planner keeps: :meth:`started` with each request, :meth:`returned` with its result.

    ``path`` '' or None: no log. A file that cannot be written is reported once through
    ``on_error`` (a message) and the planner goes on without its log.
    """

    def __init__(self, path: str | os.PathLike | None, on_error=print):
        self.path = pathlib.Path(os.path.expanduser(str(path))) if path else None
        self.on_error = on_error
        self._pending: PlanningAttempt | None = None

    def started(self, attempt: PlanningAttempt) -> None:
        self._pending = attempt if self.path is not None else None

    def returned(self, result: PlanResult) -> None:
        attempt, self._pending = self._pending, None
        if attempt is None or self.path is None:
            return
        try:
            append(self.path, dataclasses.replace(attempt, result=result_summary(result)))
        except (OSError, ValueError) as exc:
            self.on_error(f'planning log {self.path}: {exc}; no more attempts are logged')
            self.path = None
