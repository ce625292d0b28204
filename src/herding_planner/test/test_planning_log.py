"""The planning log: attempts written and read back bit for bit, and replayed to the same path."""

import dataclasses
import json

from herding_planner.planning.maps import shipped_map, with_robot_obstacles
from herding_planner.planning.planner_config import PlannerConfig, PlanResult
from herding_planner.planning.planning_log import (
    append,
    path_digest,
    PlanningAttempt,
    PlanningLogError,
    PlanningLogWriter,
    read,
    result_summary,
    same_decision,
)
import numpy as np
import pytest

CONFIG = PlannerConfig(
    max_nodes=3000, time_limit=600.0, seed=7, min_margin=0.12, step_slack=0.03, sheep_spacing=0.3
)


def _attempt(**changes) -> PlanningAttempt:
    # A failed herder left behind is an obstacle disc: the map as the scheduler plans on it.
    herding_map = with_robot_obstacles(shipped_map('lab_small'), [[0.4, 2.6]])
    herders = herding_map.start_herders + np.array([1e-13, -3e-14])  # digits that must survive
    return dataclasses.replace(
        PlanningAttempt(
            herding_map,
            CONFIG,
            herders,
            herding_map.start_sheep,
            np.zeros(len(herders), dtype=bool),
            12.35,
        ),
        **changes,
    )


def test_an_attempt_reads_back_bit_for_bit(tmp_path):
    attempt = _attempt(
        result={
            'success': False,
            'reason': 'x',
            'steps': 0,
            'tree_size': 5,
            'iterations': 2,
            'planning_time': 0.5,
            'path': '0',
        }
    )
    append(tmp_path / 'logs' / 'planning.jsonl', attempt)
    (back,) = read(tmp_path / 'logs' / 'planning.jsonl')
    assert (
        back.config == attempt.config
        and back.time == attempt.time
        and back.result == attempt.result
    )
    assert (
        back.herders.tobytes() == attempt.herders.tobytes()
        and back.sheep.tobytes() == attempt.sheep.tobytes()
    )
    assert (
        back.fixed.dtype == bool
        and not back.fixed.any()
        and len(back.fixed) == len(attempt.herders)
    )
    ws, ws_back = attempt.herding_map.workspace, back.herding_map.workspace
    assert ws_back.robot_radius == ws.robot_radius and ws_back.bounds.equals_exact(ws.bounds, 0.0)
    assert len(ws_back.obstacles) == len(ws.obstacles)
    assert all(a.equals_exact(b, 0.0) for a, b in zip(ws_back.obstacles, ws.obstacles))
    assert back.herding_map.goal.equals_exact(attempt.herding_map.goal, 0.0)


def test_a_logged_attempt_replays_to_the_same_path(tmp_path):
    log = PlanningLogWriter(tmp_path / 'planning.jsonl')
    attempt = _attempt()
    log.started(attempt)
    result = attempt.run()
    log.returned(result)
    assert result.success and result.steps > 0
    (back,) = read(tmp_path / 'planning.jsonl')
    assert back.replays_exactly
    replayed = back.run()
    assert same_decision(back.result, replayed)
    assert np.array_equal(replayed.configurations, result.configurations)


def test_the_digest_tells_paths_apart_by_one_bit():
    configurations = np.zeros((3, 4, 2))
    nudged = configurations.copy()
    nudged[1, 2, 0] = np.nextafter(0.0, 1.0)
    assert path_digest(PlanResult(True, '', configurations)) != path_digest(
        PlanResult(True, '', nudged)
    )
    summary = result_summary(PlanResult(True, '', configurations))
    assert same_decision(summary, PlanResult(True, '', configurations))
    assert not same_decision(summary, PlanResult(False, '', configurations))
    failure = result_summary(PlanResult(False, 'time out', tree_size=900))
    assert same_decision(failure, PlanResult(False, 'time out', tree_size=900))
    assert not same_decision(failure, PlanResult(False, 'time out', tree_size=901))


def test_an_attempt_that_ran_out_of_time_is_not_expected_to_replay_exactly():
    timed_out = {
        'success': False,
        'reason': 'time out after 10 s of CPU (900 iterations, 2000 nodes)',
        'steps': 0,
        'tree_size': 2000,
        'iterations': 900,
        'planning_time': 10.0,
        'path': 'x',
    }
    assert not _attempt(result=timed_out).replays_exactly
    assert _attempt(
        result=dict(timed_out, tree_size=CONFIG.max_nodes)
    ).replays_exactly  # the budget ended it
    assert not _attempt().replays_exactly  # never returned


def test_a_log_that_cannot_be_written_is_reported_once_and_planning_goes_on(tmp_path):
    errors = []
    log = PlanningLogWriter(tmp_path, errors.append)  # a directory: not a file one can append to
    for _ in range(2):
        log.started(_attempt())
        log.returned(PlanResult(False, 'no path'))
    assert len(errors) == 1 and str(tmp_path) in errors[0]


def test_no_log_is_kept_without_a_path(tmp_path):
    log = PlanningLogWriter('')
    log.started(_attempt())
    log.returned(PlanResult(False, 'no path'))
    assert list(tmp_path.iterdir()) == []


def test_a_bad_line_is_named(tmp_path):
    path = tmp_path / 'planning.jsonl'
    append(path, _attempt())
    with path.open('a') as f:
        f.write(json.dumps({'format': 'something/2'}) + '\n')
    with pytest.raises(PlanningLogError, match=r'planning.jsonl:2: .*something/2'):
        read(path)
