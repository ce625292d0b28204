"""How every herding node process runs (the ros2/demos pattern), shared by the packages
that depend on herding_planner: spin until Ctrl-C, SIGTERM or shutdown; a node whose
parameters or map file are unusable ends with a one-line message and exit code 2.

SIGINT and SIGTERM only set a flag that the spin loop reads, and rclpy installs no
handler of its own. Python's default SIGINT handler raises KeyboardInterrupt wherever the
main thread happens to be, and when that is inside a lock of the MultiThreadedExecutor's
thread pool (submitting a callback), the lock stays held and the process hangs at exit
joining the pool's threads; rclpy's handler shuts the context down at once, so a node
could not tell the others it is going (the planner's last phase flag: HOLDING).
"""
from __future__ import annotations

import faulthandler
import signal
import sys

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

from .maps import MapError

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def lightest_executor():
    """rclpy's EventsExecutor where this rclpy has it (Jazzy: rclpy >= 7.1.4): it dispatches
    from C++ instead of rebuilding a wait set in Python on every spin, which is most of a
    100 Hz node's CPU. Otherwise the SingleThreadedExecutor. (The bridge has its own copy:
    it installs without this package.)"""
    try:
        from rclpy.experimental import EventsExecutor
    except ImportError:
        return SingleThreadedExecutor()
    return EventsExecutor()


def run_node(factory, label: str, args=None, executor_factory=None) -> int:
    """Run the node ``factory()`` makes on ``executor_factory()`` (default: the lightest
    single-threaded executor there is) until it is stopped."""
    faulthandler.register(signal.SIGUSR1, all_threads=True)   # `kill -USR1`: where is it stuck?
    stop_requested = []
    for signum in STOP_SIGNALS:
        signal.signal(signum, lambda signum, frame: stop_requested.append(signum))
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = executor = None
    try:
        node = factory()
        executor = (executor_factory or lightest_executor)()
        executor.add_node(node)
        while not stop_requested and rclpy.ok():
            # A signal does not wake the wait: the timeout bounds how long it takes to notice.
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ValueError, MapError) as exc:
        print(f"{label}: cannot start: {exc}", file=sys.stderr)
        return 2
    finally:
        if executor is not None:
            executor.shutdown(timeout_sec=1.0)
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
