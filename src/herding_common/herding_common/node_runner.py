"""
How our node processes run (the ros2/demos pattern).

On the lightest executor there is, until SIGINT or SIGTERM (a systemd unit's stop), with a stack
dump on SIGUSR1; a node whose parameters are unusable ends with a one-line message and exit code 2.
Shared by the bridge and by the workstation nodes. A node's last words (the bridge's zero to the
wheels, the planner's HOLDING) go in its ``destroy_node``, which runs while the context is still
up.

The signals only set a flag that the spin loop reads, and rclpy installs no handler of its own
(call :func:`catch_stop_signals` before ``rclpy.init(...,
signal_handler_options=SignalHandlerOptions.NO)``, as :func:`run_node` does). Python's default
SIGINT handler raises KeyboardInterrupt wherever the main thread happens to be: inside a lock of
the MultiThreadedExecutor's thread pool the lock stays held and the process hangs at exit. A node
with callbacks that wait in a loop ends them in a ``request_stop`` method, which :func:`run_node`
calls before it stops the executor and waits for its callbacks. rclpy's handler shuts the context
down at once, so a node could not send its last message (the bridge's zero to the wheels, the
planner's HOLDING).
"""

from __future__ import annotations

import faulthandler
import signal
import sys
import time

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def lightest_executor():
    """
    Rclpy's EventsExecutor where this rclpy has it (Jazzy: rclpy >= 7.1.4).

    It dispatches from C++ instead of rebuilding a wait set in Python on every spin, which was
    most of a 100 Hz node's CPU and its latency tail. Otherwise the SingleThreadedExecutor.
    """
    try:
        from rclpy.experimental import EventsExecutor
    except ImportError:
        return SingleThreadedExecutor()
    return EventsExecutor()


def catch_stop_signals() -> list:
    """Install the flag-setting handlers; the returned list gets the signals received."""
    faulthandler.register(signal.SIGUSR1, all_threads=True)  # `kill -USR1`: where is it stuck?
    received: list = []
    for signum in STOP_SIGNALS:
        signal.signal(signum, lambda signum, frame: received.append(signum))
    return received


def spin_until_stopped(executor, stop_requested: list) -> None:
    while not stop_requested and rclpy.ok():
        # A signal does not wake the wait: the timeout bounds how long it takes to notice.
        executor.spin_once(timeout_sec=0.1)


def spin_in_executor_loop(executor, stop_requested: list) -> None:
    """
    As :func:`spin_until_stopped`, but in the executor's own loop, back here every 0.1 s.

    For a process of many busy nodes, where the per-call cost of ``spin_once`` shows.
    """
    never = Future()
    while not stop_requested and rclpy.ok():
        executor.spin_until_future_complete(never, timeout_sec=0.1)


def stop_executor(executor, timeout_sec: float) -> None:
    """
    Once the spin loop has ended.

    Wait (at most ``timeout_sec``) for the callbacks the executor has handed to its threads,
    running or queued, then shut it down. A MultiThreadedExecutor's pool callback that ran past
    ``shutdown`` used the executor's guard condition after ``shutdown`` had destroyed it (rclpy
    7.1.6's ``shutdown`` means to wait for them, but sets its flag first and then skips the
    wait the flag guards): "exception was never retrieved: cannot use Destroyable" at every
    planner exit.
    """
    handed_out = list(getattr(executor, '_futures', ()))  # MultiThreadedExecutor only
    deadline = time.monotonic() + timeout_sec
    while any(not f.done() for f in handed_out) and time.monotonic() < deadline:
        time.sleep(0.01)
    executor.shutdown(timeout_sec=timeout_sec)


def run_node(factory, label: str, args=None, **options) -> int:
    """
    Run the node ``factory()`` makes until it is stopped; return the exit status.

    ``options`` are :func:`run_nodes`'s (the executor, how it spins, the refused errors).
    """
    return run_nodes(lambda: [factory()], label, args, **options)


def run_nodes(
    factory,
    label: str,
    args=None,
    executor_factory=None,
    refused=(ValueError,),
    spin=spin_until_stopped,
) -> int:
    """
    Run the nodes ``factory()`` returns on one executor until stopped; return the exit status.

    The executor is ``executor_factory()`` (default: :func:`lightest_executor`), spun by
    ``spin(executor, stop_requested)``; the nodes are added in the order given and destroyed
    in reverse. The status is 0, or 2 if ``factory`` raised one of ``refused`` (bad parameters
    or an unusable map file: the message names the problem).
    """
    stop_requested = catch_stop_signals()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    nodes: list = []
    executor = None
    try:
        nodes = list(factory())
        executor = (executor_factory or lightest_executor)()
        for node in nodes:
            executor.add_node(node)
        spin(executor, stop_requested)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except refused as exc:
        print(f'{label}: cannot start: {exc}', file=sys.stderr)
        return 2
    finally:
        for node in nodes:
            if hasattr(node, 'request_stop'):
                node.request_stop()  # ends callbacks that wait in a loop (the planner's action)
        if executor is not None:
            stop_executor(executor, timeout_sec=1.0)
        for node in reversed(nodes):
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
