"""
The mission log: JSON lines of poses, phases, waypoints and cage status (no ROS).

One JSON object per line, each with ``"type"`` and ``"t"`` (simulated time [s]):

    {"type": "meta", "t": 0, "map": ..., "herders": [names], "sheep": [names],
     "goal": [[x, y], ...], ...}
    {"type": "poses", "t": 12.3,
     "herders": [[x, y], ...], "sheep": [[x, y], ...],                # measured [m], world frame
     "true_herders": [[x, y], ...], "true_sheep": [[x, y], ...]}      # the simulation's truth
    {"type": "phase", "t": 12.3, "stamp": 12.29, "phase": 2, "name": "HERDING", "step": 41,
     "duration": 0.6, "reason": "..."}           # t: received; stamp: the planner's, sent
    {"type": "waypoints", "t": 12.3, "step": 41, "targets": [[x, y], ...]}
    {"type": "cage", "t": 12.4, "all_caged": true, "min_margin": 0.21, "p_max": 0.08,
     "sheep": [{"name": ..., "caged": true, "chain": [names], "margin": 0.21}]}
    {"type": "fault", "t": 60.0, "subject": "herder_3", "what": "bridge stopped"}  # injected
    {"type": "result", "t": 80.0, "success": true, ...}

Rows of "herders" and "sheep" follow the names in "meta"; a subject not seen yet (or
reported as NaN) is null. The measured rows are the poses as the motion capture delivered
them, glitches included; the "true_" rows, from the simulated world's ground truth, are
what safety is judged on (mission_check.py). A log without them (a run without the
simulated world) is judged on the measured rows.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import json
import math
import pathlib

import numpy as np


class MissionLogWriter:
    """Write a mission log, one JSON record per line, flushed as it goes."""

    def __init__(self, path: pathlib.Path):
        self.path = pathlib.Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, 'w')

    def write(self, record: dict) -> None:
        self._file.write(json.dumps(record, allow_nan=False, default=_plain) + '\n')
        self._file.flush()

    def close(self) -> None:
        self._file.close()


def _plain(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f'cannot log {type(value).__name__}')


def finite_or_none(x: float):
    return float(x) if math.isfinite(x) else None


@dataclass
class MissionLog:
    meta: dict
    times: np.ndarray  # (T,) of the pose records [s]
    herders: np.ndarray  # (T, n, 2) measured, NaN where unseen
    sheep: np.ndarray  # (T, m, 2) measured
    true_herders: np.ndarray | None = None  # (T, n, 2) ground truth, if the log has it
    true_sheep: np.ndarray | None = None  # (T, m, 2)
    phases: list[dict] = field(default_factory=list)
    waypoints: list[dict] = field(default_factory=list)
    cages: list[dict] = field(default_factory=list)
    result: dict | None = None
    faults: list[dict] = field(default_factory=list)  # injected failures ("fault" records)

    @property
    def has_truth(self) -> bool:
        return self.true_herders is not None

    def judged_positions(self) -> tuple[np.ndarray, np.ndarray]:
        """(herders, sheep) that safety is judged on: the truth if logged, else the measured."""
        return (
            (self.true_herders, self.true_sheep) if self.has_truth else (self.herders, self.sheep)
        )

    def phase_at(self, t: float) -> int | None:
        """Return the phase in force at time t (None before the first)."""
        current = None
        for record in self.phases:
            if record['t'] > t:
                break
            current = record['phase']
        return current


def read_mission_log(path) -> MissionLog:
    meta, times, herders, sheep, phases, waypoints, cages, result = (
        None,
        [],
        [],
        [],
        [],
        [],
        [],
        None,
    )
    faults, true_herders, true_sheep = [], [], []
    with open(path) as f:
        for number, line in enumerate(f, 1):
            try:
                record = json.loads(line)
                kind = record['type']
            except (ValueError, KeyError, TypeError):
                raise ValueError(f'{path}:{number}: not a mission log record') from None
            if kind == 'meta':
                meta = record
            elif kind == 'poses':
                times.append(record['t'])
                herders.append(_rows(record['herders']))
                sheep.append(_rows(record['sheep']))
                if 'true_herders' in record:
                    true_herders.append(_rows(record['true_herders']))
                    true_sheep.append(_rows(record['true_sheep']))
            elif kind == 'phase':
                phases.append(record)
            elif kind == 'waypoints':
                waypoints.append(record)
            elif kind == 'cage':
                cages.append(record)
            elif kind == 'fault':
                faults.append(record)
            elif kind == 'result':
                result = record
    if meta is None:
        raise ValueError(f'{path}: no meta record')
    n, m = len(meta['herders']), len(meta['sheep'])
    if true_herders and len(true_herders) != len(times):
        raise ValueError(
            f'{path}: ground truth in only {len(true_herders)} of {len(times)} pose records'
        )
    truth = (
        (
            np.array(true_herders, dtype=float).reshape(-1, n, 2),
            np.array(true_sheep, dtype=float).reshape(-1, m, 2),
        )
        if true_herders
        else (None, None)
    )
    return MissionLog(
        meta,
        np.array(times, dtype=float),
        np.array(herders, dtype=float).reshape(-1, n, 2),
        np.array(sheep, dtype=float).reshape(-1, m, 2),
        *truth,
        phases,
        waypoints,
        cages,
        result,
        faults,
    )


def _rows(points) -> list:
    return [p if p is not None else [math.nan, math.nan] for p in points]
