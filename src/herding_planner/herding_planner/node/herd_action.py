"""
The planner's herding action, herding/herd (herding_msgs/action/Herd).

A mission to a goal region, with feedback until it ends. One mission at a time: a request while one
runs is refused. The wait loop runs in the executor's pool; ``idle`` is set while none runs.
"""

from __future__ import annotations

import math
import threading
import time

from herding_common import topics
from herding_msgs.action import Herd
from herding_planner.planning.maps import MapError, with_goal
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import ReentrantCallbackGroup

FEEDBACK_PERIOD = 0.1  # [s]


class HerdAction:
    """The herding action server of the planner node."""

    def __init__(self, node):
        self.node = node
        self.idle = threading.Event()  # no action is in its wait loop
        self.idle.set()
        self.server = ActionServer(
            node,
            Herd,
            topics.HERD_ACTION,
            self._execute,
            goal_callback=self._on_goal,
            cancel_callback=lambda _: CancelResponse.ACCEPT,
            callback_group=ReentrantCallbackGroup(),
        )

    def _on_goal(self, goal_request) -> GoalResponse:
        node = self.node
        with node.lock:
            if node.scheduler.active:
                node.get_logger().error('herding request refused: a mission is running')
                return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def _execute(self, goal_handle):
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
            self.idle.clear()
        try:
            return self._wait_for_mission(goal_handle, result)
        finally:
            self.idle.set()

    def _wait_for_mission(self, goal_handle, result):
        node = self.node
        """The action's wait loop: feedback until the mission ends, then its result."""
        while True:
            time.sleep(FEEDBACK_PERIOD)
            if node._shutting_down:
                result.success, result.reason = False, 'the planner shut down'
                goal_handle.abort()
                return result
            with node.lock:
                s = node.scheduler.state
                monitor = node.scheduler.monitor_
                if goal_handle.is_cancel_requested:
                    node.scheduler.stop(node._now(), 'cancelled by the client')
                    node._log_events()
                if s.finished:
                    result.success, result.reason = s.success, '' if s.success else s.reason
                    result.steps, result.replans = s.steps, s.replans
                    result.unsafe_steps = s.unsafe_steps
                    result.min_margin = (
                        float(monitor.min_margin) if math.isfinite(monitor.min_margin) else 0.0
                    )
                    result.p_max = float(monitor.max_p)
                    result.elapsed = node._mission_time(node._now())
                    if goal_handle.is_cancel_requested:
                        goal_handle.canceled()
                    elif s.success:
                        goal_handle.succeed()
                    else:
                        goal_handle.abort()
                    return result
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
