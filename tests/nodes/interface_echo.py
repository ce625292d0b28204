#!/usr/bin/env python3
"""
A node that answers round-trip tests for every interface of a package.

* message ``pkg/msg/Name``: everything on ``roundtrip/Name/ping`` is republished
  unchanged on ``roundtrip/Name/pong``;
* service ``pkg/srv/Name`` on ``roundtrip/Name``: a request equal to the shared
  sample (seed "request") is answered with the sample response (seed "response"),
  anything else with an empty response;
* action ``pkg/action/Name`` on ``roundtrip/Name``: a goal equal to the sample goal
  gets sample feedback and succeeds with the sample result; any other goal aborts.

Usage: interface_echo.py [PACKAGE]   (default herding_msgs)
"""

import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from interface_samples import interface_class, interface_names, sample  # noqa: E402
import rclpy  # noqa: E402
from rclpy.action import ActionServer  # noqa: E402
from rclpy.callback_groups import ReentrantCallbackGroup  # noqa: E402
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor  # noqa: E402
from rclpy.node import Node  # noqa: E402

FEEDBACK_REPEATS = 5


class InterfaceEcho(Node):
    """Echo every message and service request of one interface package."""

    def __init__(self, package: str):
        super().__init__('interface_echo')
        group = ReentrantCallbackGroup()
        names = interface_names(package)
        self._keep = []
        for name in names['msg']:
            msg_type = interface_class(package, 'msg', name)
            pub = self.create_publisher(msg_type, f'roundtrip/{name}/pong', 10)
            self._keep.append(
                self.create_subscription(
                    msg_type, f'roundtrip/{name}/ping', pub.publish, 10, callback_group=group
                )
            )
        for name in names['srv']:
            srv_type = interface_class(package, 'srv', name)
            self._keep.append(
                self.create_service(
                    srv_type,
                    f'roundtrip/{name}',
                    self._service_handler(srv_type),
                    callback_group=group,
                )
            )
        for name in names['action']:
            action_type = interface_class(package, 'action', name)
            self._keep.append(
                ActionServer(
                    self,
                    action_type,
                    f'roundtrip/{name}',
                    self._action_handler(action_type),
                    callback_group=group,
                )
            )
        self.get_logger().info(
            f'interface echo ready: {len(names["msg"])} messages, {len(names["srv"])} services, '
            f'{len(names["action"])} actions of {package}'
        )

    def _service_handler(self, srv_type):
        def handle(request, response):
            if request == sample(srv_type.Request, 'request'):
                return sample(srv_type.Response, 'response')
            self.get_logger().error(
                f'{srv_type.__name__} request differs from the sample: {request}'
            )
            return response

        return handle

    def _action_handler(self, action_type):
        def execute(goal_handle):
            if goal_handle.request != sample(action_type.Goal, 'goal'):
                self.get_logger().error(f'{action_type.__name__} goal differs from the sample')
                goal_handle.abort()
                return action_type.Result()
            for _ in range(FEEDBACK_REPEATS):
                goal_handle.publish_feedback(sample(action_type.Feedback, 'feedback'))
                time.sleep(0.1)
            goal_handle.succeed()
            return sample(action_type.Result, 'result')

        return execute


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    rclpy.init()
    node = InterfaceEcho(argv[0] if argv else 'herding_msgs')
    executor = MultiThreadedExecutor(num_threads=4)
    executor.add_node(node)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.get_logger().info('interface echo shutting down')
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
