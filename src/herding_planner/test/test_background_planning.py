"""Planning in a child process: results come back, one sent just before the child exits too."""

import os
import signal
import time

from herding_planner.planning.background_planning import BackgroundPlanner
from herding_planner.planning.maps import shipped_map
from herding_planner.planning.planning_log import PlanningAttempt
from herding_planner.planning.rrt_caging_planner import PlannerConfig
import numpy as np

CONFIG = PlannerConfig(herder_speed=0.2, sheep_speed=0.08, time_limit=60.0)


def no_cage_start(herding_map):
    """Three herders in a row beside the sheep: the planner refuses at once with a known reason."""
    sheep = herding_map.start_sheep[:1]
    herders = sheep + np.array([[0.5, 0.0], [0.5, 0.4], [0.5, -0.4]])
    return herders, sheep


def wait_for(planner, timeout=60.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        result = planner.result()
        if result is not None:
            return result
        time.sleep(0.01)
    raise AssertionError('no planning result in time')


class SlowPoll:
    """
    A pipe end whose first poll says 'nothing yet' only after the child has exited.

    The child's result arrives between the poll and the liveness check.
    """

    def __init__(self, connection, process):
        self._connection, self._process, self._first = connection, process, True

    def poll(self, *args):
        if self._first:
            self._first = False
            self._process.join()
            return False
        return self._connection.poll(*args)

    def __getattr__(self, name):
        return getattr(self._connection, name)


def test_the_child_s_result_comes_back():
    herding_map = shipped_map('lab_empty')
    planner = BackgroundPlanner()
    planner.start(PlanningAttempt(herding_map, CONFIG, *no_cage_start(herding_map)))
    assert planner.busy
    result = wait_for(planner)
    assert not result.success
    assert result.reason.startswith('no initial cage'), result.reason
    assert not planner.busy


def test_a_result_sent_just_before_the_child_exits_is_not_lost():
    herding_map = shipped_map('lab_empty')
    planner = BackgroundPlanner()
    planner.start(PlanningAttempt(herding_map, CONFIG, *no_cage_start(herding_map)))
    planner._connection = SlowPoll(planner._connection, planner._process)
    result = wait_for(planner)
    assert result.reason.startswith('no initial cage'), result.reason


def test_a_child_that_dies_is_reported_with_its_exit_code():
    herding_map = shipped_map('lab_clutter')
    planner = BackgroundPlanner()
    planner.start(
        PlanningAttempt(herding_map, CONFIG, herding_map.start_herders, herding_map.start_sheep)
    )
    os.kill(planner._process.pid, signal.SIGKILL)
    result = wait_for(planner)
    assert not result.success
    assert (
        result.reason
        == f'the planning process ended without a result (exit code {-signal.SIGKILL})'
    )
    assert not planner.busy


def test_stop_ends_a_running_attempt():
    herding_map = shipped_map('lab_clutter')
    planner = BackgroundPlanner()
    planner.start(
        PlanningAttempt(herding_map, CONFIG, herding_map.start_herders, herding_map.start_sheep)
    )
    process = planner._process
    planner.stop()
    assert not planner.busy
    assert not process.is_alive()
    assert planner.result() is None
