"""The running mission on disk, so that a planner restarted mid-mission resumes it.

An action goal does not outlive its server: when the planner process dies (a crash, a
power cut, ``systemctl restart``), the client's goal is gone with it. The planner
therefore writes the running mission's goal region to a small JSON file when the
mission begins, touches the file while it runs, and deletes it when the mission ends
(succeeded, failed or cancelled). A planner that finds a *fresh* record at start-up
resumes that mission from the measured state (cage acquisition or the caging planner
from where the herders and sheep are now); a stale record (not touched for
``max_age`` seconds of wall time) is left alone: a robot must not set off on a mission
someone started hours ago. A planner stopped by a signal keeps the record (a service
manager's restart is a stop and a start); cancel the mission to end it for good.

The file is written atomically (a temporary file, then ``os.replace``), so a crash
while writing leaves the old record or none, never half of one. Wall time, not the
node's clock: the record is about the process, and simulated time restarts with it.
"""
from __future__ import annotations

import json
import math
import os
import pathlib
import time
from dataclasses import dataclass

FORMAT = "herding_mission/1"


class MissionRecordError(ValueError):
    """A record file that cannot be used; the message names the problem."""


@dataclass(frozen=True)
class RecordedMission:
    map_name: str
    goal: list[list[float]]          # goal region polygon, [[x, y], ...] in the world frame [m]
    planning_time_limit: float       # [s] of CPU per planning attempt
    begun: float                     # wall time the mission began [s since the epoch]


class MissionRecord:
    """The record file at ``path`` ('' or None: no record is kept)."""

    def __init__(self, path: str | os.PathLike | None, max_age: float = 120.0):
        self.path = pathlib.Path(os.path.expanduser(str(path))) if path else None
        if not (math.isfinite(max_age) and max_age > 0):
            raise ValueError(f"max_age must be a positive number, got {max_age}")
        self.max_age = max_age

    @property
    def enabled(self) -> bool:
        return self.path is not None

    def save(self, mission: RecordedMission) -> None:
        if self.path is None:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        text = json.dumps({"format": FORMAT, "map": mission.map_name, "goal": mission.goal,
                           "planning_time_limit": mission.planning_time_limit, "begun": mission.begun}, indent=1)
        partial = self.path.with_name(self.path.name + ".partial")
        partial.write_text(text + "\n")
        os.replace(partial, self.path)

    def touch(self) -> None:
        """Mark the mission as still running (its age counts from the last touch)."""
        if self.path is not None and self.path.exists():
            os.utime(self.path)

    def clear(self) -> None:
        if self.path is not None:
            self.path.unlink(missing_ok=True)

    def pending(self, now: float | None = None) -> RecordedMission | None:
        """The recorded mission if there is a fresh one; None if there is none.

        Raises :class:`MissionRecordError` for a stale or unreadable record (the caller
        logs it and does not resume)."""
        if self.path is None or not self.path.exists():
            return None
        now = time.time() if now is None else now
        age = now - self.path.stat().st_mtime
        if age > self.max_age:
            raise MissionRecordError(f"the mission recorded in {self.path} was last running {age:.0f} s ago "
                                     f"(more than {self.max_age:g} s): not resumed")
        try:
            data = json.loads(self.path.read_text())
        except (OSError, ValueError) as exc:
            raise MissionRecordError(f"mission record {self.path} is unreadable: {exc}") from exc
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise MissionRecordError(f"mission record {self.path} is not a {FORMAT} record")
        try:
            goal = [[float(x), float(y)] for x, y in data["goal"]]
            mission = RecordedMission(str(data["map"]), goal, float(data["planning_time_limit"]),
                                      float(data["begun"]))
        except (KeyError, TypeError, ValueError) as exc:
            raise MissionRecordError(f"mission record {self.path} is malformed: {exc!r}") from exc
        if len(goal) < 3 or not all(math.isfinite(v) for point in goal for v in point):
            raise MissionRecordError(f"mission record {self.path}: the goal needs >= 3 finite points")
        if not (math.isfinite(mission.planning_time_limit) and mission.planning_time_limit > 0):
            raise MissionRecordError(f"mission record {self.path}: planning_time_limit must be > 0")
        return mission
