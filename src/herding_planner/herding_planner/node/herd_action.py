"""
The planner's herding action, herding/herd (herding_msgs/action/Herd).

A mission to a goal region, with feedback until it ends. One mission at a time: a request while one
runs is refused. The goal's execute callback is a coroutine that waits for the mission's end
without holding a thread: a feedback timer publishes the feedback and, once the mission has ended,
sets the goal's final state and wakes it. So the node runs on a single-threaded executor.
"""

from __future__ import annotations

import math

from herding_common import topics
from herding_msgs.action import Herd
from herding_planner.planning.maps import MapError, with_goal
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.task import Future

FEEDBACK_PERIOD = 0.1  # [s] of wall time


class HerdAction:
    """The herding action server of the planner node."""

    def __init__(self, node):
        self.node = node
        self._goal = None  # the goal handle of the running mission, if an action started it
        self._done: Future | None = None  # its result, once the mission has ended
        self.server = ActionServer(
            node,
            Herd,
            topics.HERD_ACTION,
            self._execute,
            goal_callback=self._on_goal,
            cancel_callback=lambda _: CancelResponse.ACCEPT,
        )
        # Wall time: feedback keeps coming however slowly simulated time runs.
        node.create_timer(FEEDBACK_PERIOD, self._feedback_tick, clock=node.steady)

    def _on_goal(self, goal_request) -> GoalResponse:
        node = self.node
        with node.lock:
            if node.scheduler.active or self._goal is not None:
                node.get_logger().error('herding request refused: a mission is running')
                return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    async def _execute(self, goal_handle):
        node = self.node
        request = goal_handle.request
        result = Herd.Result()
        with node.lock:
            try:
                herding_map = node.map
                points = [(p.x, p.y) for p in request.goal_region.points]
                if points:
                    herding_map = with_goal(node.map, points)
            except MapError as exc:
                node.get_logger().error(f'herding request refused: {exc}')
                result.success, result.reason = False, f'invalid goal region: {exc}'
                goal_handle.abort()
                return result
            if node.scheduler.active:
                result.success, result.reason = False, 'a mission is running'
                goal_handle.abort()
                return result
            if request.planning_time_limit > 0:
                node.planning_time_limit = float(request.planning_time_limit)
            node.autostart, node._resume = False, None
            node._begin(node._now(), herding_map)
            self._goal, self._done = goal_handle, Future()
        return await self._done

    def stop(self) -> None:
        """Abort the running goal, if any: the node shuts down."""
        with self.node.lock:
            if self._goal is not None:
                result = Herd.Result(success=False, reason='the planner shut down')
                self._end(self._goal.abort, result)

    def _end(self, set_state, result) -> None:
        set_state()
        done = self._done
        self._goal, self._done = None, None
        done.set_result(result)

    def _feedback_tick(self) -> None:
        node = self.node
        goal_handle = self._goal
        if goal_handle is None:
            return
        with node.lock:
            s = node.scheduler.state
            monitor = node.scheduler.monitor_
            if goal_handle.is_cancel_requested and not s.finished:
                node.scheduler.stop(node._now(), 'cancelled by the client')
                node._log_events()
            if s.finished:
                result = Herd.Result()
                result.success, result.reason = s.success, '' if s.success else s.reason
                result.steps, result.replans = s.steps, s.replans
                result.unsafe_steps = s.unsafe_steps
                result.min_margin = (
                    float(monitor.min_margin) if math.isfinite(monitor.min_margin) else 0.0
                )
                result.p_max = float(monitor.max_p)
                result.elapsed = node._mission_time(node._now())
                if goal_handle.is_cancel_requested:
                    self._end(goal_handle.canceled, result)
                elif s.success:
                    self._end(goal_handle.succeed, result)
                else:
                    self._end(goal_handle.abort, result)
                return
            fb = Herd.Feedback()
            fb.phase, fb.step, fb.total_steps = s.phase, s.path_index, s.path_length
            fb.progress = float(s.path_index / s.path_length) if s.path_length else 0.0
            last = monitor.last
            fb.cage_margin = (
                float(last.min_margin)
                if last is not None and math.isfinite(last.min_margin)
                else 0.0
            )
            fb.p_max = float(last.p_max) if last is not None else 0.0
        goal_handle.publish_feedback(fb)
