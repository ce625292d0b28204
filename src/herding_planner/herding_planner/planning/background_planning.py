"""
Planning in a process of its own, so the planner node stays responsive (no ROS).

The RRT caging planner is CPU-bound Python: run in a thread it holds the GIL for
seconds and starves the node's executor (phase heartbeats, pose callbacks, the live
monitor). Here each planning attempt runs in a child process forked from a
"forkserver" that has the planning modules and their compiled kernels loaded already
(planning_worker.py); the result comes back
through a pipe. :meth:`BackgroundPlanner.stop` ends an attempt that is no longer wanted.
The child runs at a lower CPU priority (``PLANNING_NICENESS``): on a busy machine the
node's control of the herders comes first, and the planning time limit counts the child's
own CPU time. (Nice values order processes within one session's scheduling group on
Linux with autogroups: the child stays in the node's.)
"""

from __future__ import annotations

import multiprocessing
from multiprocessing import forkserver
import os
import threading

from herding_planner.planning.planner_config import PlanResult
from herding_planner.planning.planning_log import PlanningAttempt

PLANNING_NICENESS = 10
_CONTEXT = multiprocessing.get_context('forkserver')
_CONTEXT.set_forkserver_preload(['herding_planner.planning.planning_worker'])


def _plan(connection, attempt: PlanningAttempt) -> None:
    # The node's own control (poses, heartbeats, the monitor) comes first on a busy machine.
    os.nice(PLANNING_NICENESS)
    try:
        result = attempt.run()
    except ValueError as exc:  # a measured state the planner refuses: a failed attempt
        result = PlanResult(False, f'planner refused the measured state: {exc}')
    connection.send(result)
    connection.close()


class BackgroundPlanner:
    """Run one planning attempt at a time in a child process."""

    def __init__(self):
        self._process = None
        self._connection = None
        # Boot the forkserver now (it imports numpy, gudhi, shapely, scipy and loads the
        # kernels: seconds on a busy machine), not inside the first planning request.
        threading.Thread(
            target=forkserver.ensure_running, name='forkserver-boot', daemon=True
        ).start()

    @property
    def busy(self) -> bool:
        return self._process is not None

    def start(self, attempt: PlanningAttempt) -> None:
        """Begin one planning attempt (an attempt still running is stopped first)."""
        self.stop()
        receive, send = _CONTEXT.Pipe(duplex=False)
        self._process = _CONTEXT.Process(
            target=_plan, args=(send, attempt), name='caging-planner', daemon=True
        )
        self._process.start()
        send.close()
        self._connection = receive

    def result(self) -> PlanResult | None:
        """Return the attempt's result once it is there (the planner is then free), else None."""
        if self._process is None:
            return None
        # Liveness first: a child that sends its result and exits between a poll and
        # the liveness check would otherwise lose a result that is in the pipe.
        alive = self._process.is_alive()
        if self._connection.poll():
            try:
                result = self._connection.recv()
            except EOFError:
                result = None
            if result is not None:
                self._reap()
                return result
        if not alive:
            code = self._process.exitcode
            self._reap()
            return PlanResult(
                False, f'the planning process ended without a result (exit code {code})'
            )
        return None

    def stop(self) -> None:
        if self._process is not None and self._process.is_alive():
            self._process.terminate()
        self._reap()

    def _reap(self) -> None:
        if self._process is not None:
            self._process.join(timeout=5)
            self._connection.close()
        self._process = self._connection = None
