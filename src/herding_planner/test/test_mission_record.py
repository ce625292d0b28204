"""The mission record: what a restarted planner reads to resume a mission."""

import json
import os
import time

from herding_planner.mission.mission_record import (
    MissionRecord,
    MissionRecordError,
    RecordedMission,
)
import pytest

MISSION = RecordedMission('lab_small', [[2.7, 0.9], [3.8, 0.9], [3.8, 2.1]], 7.5, 1_700_000_000.0)


def test_a_saved_mission_is_pending_until_cleared(tmp_path):
    record = MissionRecord(tmp_path / 'nested' / 'mission.json')
    assert record.pending() is None
    record.save(MISSION)
    assert record.pending() == MISSION
    assert not list(record.path.parent.glob('*.partial'))  # written whole, then moved in place
    record.clear()
    assert record.pending() is None
    record.clear()  # clearing twice is harmless


def test_no_path_keeps_no_record(tmp_path):
    record = MissionRecord('')
    assert not record.enabled
    record.save(MISSION)
    record.touch()
    assert record.pending() is None
    assert not list(tmp_path.iterdir())


def test_a_record_not_touched_for_max_age_is_not_resumed(tmp_path):
    record = MissionRecord(tmp_path / 'mission.json', max_age=60.0)
    record.save(MISSION)
    old = time.time() - 61.0
    os.utime(record.path, (old, old))
    with pytest.raises(MissionRecordError, match='last running 61 s ago'):
        record.pending()
    record.touch()  # a running mission keeps it fresh
    assert record.pending() == MISSION


@pytest.mark.parametrize(
    'text, problem',
    [
        ('{not json', 'unreadable'),
        ('["herding_mission/1"]', 'not a herding_mission/1 record'),
        ('{"format": "herding_mission/1", "map": "lab_small"}', 'malformed'),
        (
            '{"format": "herding_mission/1", "map": "m", "goal": [[0, 0], [1, 0]], '
            '"planning_time_limit": 1, "begun": 0}',
            '>= 3 finite points',
        ),
        (
            '{"format": "herding_mission/1", "map": "m", "goal": [[0, 0], [1, 0], [1, NaN]], '
            '"planning_time_limit": 1, "begun": 0}',
            '>= 3 finite points',
        ),
        (
            '{"format": "herding_mission/1", "map": "m", "goal": [[0, 0], [1, 0], [1, 1]], '
            '"planning_time_limit": -1, "begun": 0}',
            'planning_time_limit must be > 0',
        ),
    ],
)
def test_a_damaged_record_is_refused_with_the_problem_named(tmp_path, text, problem):
    path = tmp_path / 'mission.json'
    path.write_text(text)
    with pytest.raises(MissionRecordError, match=problem):
        MissionRecord(path).pending()


def test_the_record_is_plain_json_with_its_format(tmp_path):
    record = MissionRecord(tmp_path / 'mission.json')
    record.save(MISSION)
    data = json.loads(record.path.read_text())
    assert data['format'] == 'herding_mission/1' and data['goal'] == MISSION.goal


def test_max_age_must_be_positive():
    with pytest.raises(ValueError, match='max_age'):
        MissionRecord('x.json', max_age=0.0)
