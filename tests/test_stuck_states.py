"""The stuck states of tests/fixtures/stuck_states/ (replayed by benchmarks/stuck_states.py):
each entry of the index is one readable planning attempt of a caged flock, so that a change
of the planning log's format or of the caging core cannot leave them behind unnoticed."""
import pathlib
import sys

from herding_planner.caging.cage_verification import verify_cage
from herding_planner.planning.planning_log import read

BENCHMARKS = pathlib.Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))       # the benchmark imports its siblings, as when run from there
from stuck_states import load_states  # noqa: E402


def test_every_stuck_state_is_one_logged_attempt_of_a_caged_flock():
    states = load_states()
    assert len(states) >= 3 and len({s["name"] for s in states}) == len(states)
    for state in states:
        (attempt,) = read(state["path"])
        assert state["mode"] in ("wander", "escape", "away_from_goal") and state["found"]
        assert attempt.result is not None and attempt.replays_exactly, state["name"]
        assert attempt.config.max_nodes == 100_000        # the simulation's node budget
        report = verify_cage(attempt.herders, attempt.sheep)
        assert report.all_caged and report.min_margin > attempt.config.step_slack, state["name"]
        assert attempt.herding_map.workspace.points_free(attempt.herders).all()
