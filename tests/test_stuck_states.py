"""
The stuck states of tests/fixtures/stuck_states/ (replayed by benchmarks/stuck_states.py).

Each entry of the index is one readable planning attempt of a caged flock, so that a change of the
planning log's format or of the caging core cannot leave them behind unnoticed; each attempt
replays offline to its logged decision on its node budget; and from the states the missions stalled
in, an offline mission (the phase scheduler, the planner on the simulation's node budget, the
simulated world and sheep, judged on the world's truth) gets out. Sheep seed 0 each: the benchmark
runs more seeds and reports those that still stall (docs/results/partial_plans.md).
"""

import dataclasses
import pathlib
import sys

from herding_planner.caging.cage_verification import verify_cage
from herding_planner.planning.planning_log import read, same_decision
import pytest

BENCHMARKS = pathlib.Path(__file__).resolve().parents[1] / 'benchmarks'
sys.path.insert(0, str(BENCHMARKS))  # the benchmark imports its siblings, as when run from there
from offline_mission import run_mission  # noqa: E402, I100
from stuck_states import load_states  # noqa: E402


def _state(name: str) -> dict:
    return next(s for s in load_states() if s['name'] == name)


def _mission_from(state: dict, time_limit: float) -> dict:
    return run_mission(
        start_from=f'{state["path"]}:0',
        mode=state['mode'],
        ratio=float(state['ratio']),
        seed=0,
        time_limit=time_limit,
        max_nodes=100_000,
        quiet=True,
    )


def test_every_stuck_state_is_one_logged_attempt_of_a_caged_flock():
    states = load_states()
    assert len(states) >= 3 and len({s['name'] for s in states}) == len(states)
    for state in states:
        (attempt,) = read(state['path'])
        assert state['mode'] in ('wander', 'escape', 'away_from_goal') and state['found']
        assert attempt.result is not None and attempt.replays_exactly, state['name']
        assert attempt.config.max_nodes == 100_000  # the simulation's node budget
        report = verify_cage(attempt.herders, attempt.sheep)
        assert report.all_caged and report.min_margin > attempt.config.step_slack, state['name']
        assert attempt.herding_map.workspace.points_free(attempt.herders).all()


@pytest.mark.parametrize('name', [s['name'] for s in load_states()])
def test_each_stuck_state_replays_offline_to_its_logged_decision(name):
    (attempt,) = read(_state(name)['path'])
    assert same_decision(attempt.result, attempt.run()), name


def test_from_the_settled_flock_at_the_passage_the_mission_advances_through_it():
    # At d1def41 the planner found no path from here in 21 attempts in a row (nor in one of
    # 400,000 nodes) and the team stood. Its tree held cages with the flock 0.8 m farther
    # along: the attempt now returns the path to them, and the mission plans on from there.
    state = _state('lab_narrow_passage_3_escape_passage')
    (attempt,) = read(state['path'])
    partial = dataclasses.replace(
        attempt, config=dataclasses.replace(attempt.config, partial_paths=True)
    ).run()
    assert partial.success and partial.partial and partial.flock_progress > 0.5, partial.reason
    result = _mission_from(state, time_limit=150.0)
    assert result['uncaged'] == 0
    # The flock's centre from x = 3.32 m into the passage (the wall spans x 3.8-4.2 m).
    assert result['flock_end'][0] - result['flock_start'][0] > 0.6, result


def test_from_the_jammed_worn_cage_in_clutter_the_mission_reaches_the_goal():
    state = _state('lab_clutter_2_escape_worn')
    result = _mission_from(state, time_limit=400.0)
    assert result['success'] and result['uncaged'] == 0, result
