"""
The running mission on disk, so that a planner restarted mid-mission resumes it.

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

from dataclasses import dataclass
import json
import math
import os
import pathlib
import time

FORMAT = 'herding_mission/1'


class MissionRecordError(ValueError):
    """A record file that cannot be used; the message names the problem."""


@dataclass(frozen=True)
class RecordedMission:
    map_name: str
    goal: list[list[float]]  # goal region polygon, [[x, y], ...] in the world frame [m]
    planning_time_limit: float  # [s] of CPU per planning attempt
    begun: float  # wall time the mission began [s since the epoch]


class MissionRecord:
    """The record file at ``path`` ('' or None: no record is kept)."""

    def __init__(self, path: str | os.PathLike | None, max_age: float = 120.0):
        self.path = pathlib.Path(os.path.expanduser(str(path))) if path else None
        if not (math.isfinite(max_age) and max_age > 0):
            raise ValueError(f'max_age must be a positive number, got {max_age}')
        self.max_age = max_age

    @property
    def enabled(self) -> bool:
        return self.path is not None

    def save(self, mission: RecordedMission) -> None:
        if self.path is None:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        text = json.dumps(
            {
                'format': FORMAT,
                'map': mission.map_name,
                'goal': mission.goal,
                'planning_time_limit': mission.planning_time_limit,
                'begun': mission.begun,
            },
            indent=1,
        )
        partial = self.path.with_name(self.path.name + '.partial')
        partial.write_text(text + '\n')
        os.replace(partial, self.path)

    def touch(self) -> None:
        """Mark the mission as still running (its age counts from the last touch)."""
        if self.path is not None and self.path.exists():
            os.utime(self.path)

    def clear(self) -> None:
        if self.path is not None:
            self.path.unlink(missing_ok=True)

    def pending(self, now: float | None = None) -> RecordedMission | None:
        """
        Return the recorded mission if there is a fresh one; None if there is none.

        Raises :class:`MissionRecordError` for a stale or unreadable record (the caller
        logs it and does not resume).
        """
        if self.path is None or not self.path.exists():
            return None
        now = time.time() if now is None else now
        age = now - self.path.stat().st_mtime
        if age > self.max_age:
            raise MissionRecordError(
                f'the mission recorded in {self.path} was last running {age:.0f} s ago '
                f'(more than {self.max_age:g} s): not resumed'
            )
        try:
            data = json.loads(self.path.read_text())
        except (OSError, ValueError) as exc:
            raise MissionRecordError(f'mission record {self.path} is unreadable: {exc}') from exc
        if not isinstance(data, dict) or data.get('format') != FORMAT:
            raise MissionRecordError(f'mission record {self.path} is not a {FORMAT} record')
        try:
            goal = [[float(x), float(y)] for x, y in data['goal']]
            mission = RecordedMission(
                str(data['map']), goal, float(data['planning_time_limit']), float(data['begun'])
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise MissionRecordError(f'mission record {self.path} is malformed: {exc!r}') from exc
        if len(goal) < 3 or not all(math.isfinite(v) for point in goal for v in point):
            raise MissionRecordError(
                f'mission record {self.path}: the goal needs >= 3 finite points'
            )
        if not (math.isfinite(mission.planning_time_limit) and mission.planning_time_limit > 0):
            raise MissionRecordError(
                f'mission record {self.path}: planning_time_limit must be > 0'
            )
        return mission


TOUCH_PERIOD = 1.0  # [s] of wall time between touches of the running mission's record


class RecordKeeper:
    """
    The planner's use of its record.

    What to resume at start-up, and the record kept while a mission runs. A record that cannot
    be written (a full disk, a read-only path) is reported through ``log_error`` once, not
    fatal: the mission goes on without it.
    """

    def __init__(self, record: MissionRecord, log_error, log_warning):
        self.record = record
        self._log_error, self._log_warning = log_error, log_warning
        self._touched = -math.inf
        self._failed = False

    def resumable(self, herding_map, with_goal):
        """
        Return (``herding_map`` with the recorded goal, the record) of a mission to resume.

        None if none is recorded, or if it cannot be resumed here (logged).
        """
        try:
            mission = self.record.pending()
        except MissionRecordError as exc:
            self._log_error(str(exc))
            return None
        if mission is None:
            return None
        if mission.map_name != herding_map.name:
            self._log_error(
                f"the mission in {self.record.path} was on map '{mission.map_name}', this "
                f"planner runs '{herding_map.name}': not resumed"
            )
            return None
        try:
            resumed_map = with_goal(herding_map, mission.goal)
        except ValueError as exc:
            self._log_error(f'the mission in {self.record.path} is not resumed: {exc}')
            return None
        begun = time.strftime('%Y-%m-%d %H:%M:%S', time.localtime(mission.begun))
        self._log_warning(
            f'resuming the mission begun {begun} (recorded in {self.record.path}): '
            f'the planner was restarted mid-mission; it starts once every subject is seen'
        )
        return resumed_map, mission

    def _keep(self, action, what: str) -> None:
        try:
            action()
            self._failed = False
        except OSError as exc:
            if not self._failed:
                self._log_error(f'mission record {self.record.path}: cannot {what}: {exc}')
            self._failed = True

    def begun(self, mission: RecordedMission, now: float) -> None:
        """Note that a mission began (``now``: steady clock [s])."""
        self._keep(lambda: self.record.save(mission), 'write it')
        self._touched = now

    def running(self, now: float) -> None:
        if self.record.enabled and now - self._touched >= TOUCH_PERIOD:
            self._touched = now
            self._keep(self.record.touch, 'touch it')

    def ended(self) -> None:
        self._keep(self.record.clear, 'delete it')
