"""How every herding node process runs (the ros2/demos pattern), shared by the packages
that depend on herding_planner: spin until Ctrl-C or shutdown; a node whose parameters
or map file are unusable ends with a one-line message and exit code 2."""
from __future__ import annotations

import sys

import rclpy
from rclpy.executors import ExternalShutdownException

from .maps import MapError


def run_node(factory, label: str, args=None, executor_factory=None) -> int:
    rclpy.init(args=args)
    node = None
    try:
        node = factory()
        if executor_factory is None:
            rclpy.spin(node)
        else:
            executor = executor_factory()
            executor.add_node(node)
            executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ValueError, MapError) as exc:
        print(f"{label}: cannot start: {exc}", file=sys.stderr)
        return 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
