"""
Node-test harness for plain pytest (no launch_testing).

Loaded as a pytest plugin by ``tests/conftest.py``. It gives

* every test *run* its own ``ROS_DOMAIN_ID`` (a free one, held by a lock file for
  the length of the run, so that parallel runs on one machine never hear each
  other) and confines DDS to this machine with
  ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``;
* the ``ros`` fixture: a fresh ``rclpy`` Context per test with a
  ``SingleThreadedExecutor`` spinning in a background thread, nodes made in that
  context, message collectors and ``wait_for_message`` with a timeout;
* the ``launch`` fixture: node executables started as subprocesses, stopped with
  SIGINT (as Ctrl-C would) and checked for a clean exit, their output captured to a
  file and attached to the report of a failing test.
"""

from __future__ import annotations

import fcntl
import os
import pathlib
import queue
import random
import signal
import subprocess
import sys
import tempfile
import threading
import time
from typing import Any, Callable, Iterable, Optional

import pytest

# Domain ids 1..100 leave room for the participant ports of several nodes per domain.
_DOMAIN_IDS = range(1, 101)
_LOCK_DIR = pathlib.Path(tempfile.gettempdir())
_domain_lock_file = None  # held open for the whole run


def allocate_domain_id() -> int:
    """Pick a ROS_DOMAIN_ID no other test run on this machine holds, and hold it."""
    global _domain_lock_file
    wanted = os.environ.get('HERDING_TEST_DOMAIN_ID')
    candidates = [int(wanted)] if wanted else random.sample(list(_DOMAIN_IDS), len(_DOMAIN_IDS))
    for domain_id in candidates:
        lock = open(_LOCK_DIR / f'herding-ros-domain-{domain_id}.lock', 'w')
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            lock.close()
            continue
        _domain_lock_file = lock
        return domain_id
    raise RuntimeError('every ROS_DOMAIN_ID in 1..100 is held by another test run')


def pytest_configure(config):
    # A shell that starts us in the background (as CI may) leaves SIGINT ignored, and an
    # ignored signal stays ignored in every child: node processes could not be stopped
    # with Ctrl-C. A handler is reset to the default on exec, so install one.
    if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    # Before anything imports rclpy or starts a process: both read these at start-up.
    os.environ['ROS_DOMAIN_ID'] = str(allocate_domain_id())
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ.pop('ROS_STATIC_PEERS', None)
    os.environ.pop('ROS_LOCALHOST_ONLY', None)  # deprecated in Jazzy; it would override the range
    os.environ.setdefault('ROS_LOG_DIR', tempfile.mkdtemp(prefix='herding-ros-log-'))
    config.stash[_domain_key] = os.environ['ROS_DOMAIN_ID']


_domain_key = pytest.StashKey[str]()


def pytest_report_header(config):
    return (
        f'ROS_DOMAIN_ID={config.stash[_domain_key]} '
        f'ROS_AUTOMATIC_DISCOVERY_RANGE={os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"]}'
    )


# --------------------------------------------------------------------------- in-process nodes


class MessageCollector:
    """Every message received on one topic, in order, for waiting on."""

    def __init__(self, node, msg_type, topic: str, qos):
        self.topic = topic
        self.messages: list = []
        self._queue: queue.Queue = queue.Queue()
        self.subscription = node.create_subscription(msg_type, topic, self._queue.put, qos)

    def _drain(self):
        while True:
            try:
                self.messages.append(self._queue.get_nowait())
            except queue.Empty:
                return

    def received(self) -> list:
        """Every message received so far."""
        self._drain()
        return self.messages

    def wait_for(
        self,
        predicate: Callable[[Any], bool] = lambda m: True,
        timeout: float = 10.0,
        since: int = 0,
    ):
        """
        Return the first message (received so far or within ``timeout`` s) that fits.

        ``since``: skip the first ``since`` messages (``len(messages)`` before an action,
        to wait for what comes after it; equal messages cannot be told apart otherwise).
        """
        deadline = time.monotonic() + timeout
        seen = since
        while True:
            self._drain()
            for msg in self.messages[seen:]:
                if predicate(msg):
                    return msg
            seen = len(self.messages)
            left = deadline - time.monotonic()
            if left <= 0:
                raise AssertionError(
                    f'no fitting message on {self.topic} within {timeout} s '
                    f'({len(self.messages)} received; last: '
                    f'{self.messages[-1] if self.messages else None})'
                )
            try:
                self.messages.append(self._queue.get(timeout=min(left, 0.1)))
            except queue.Empty:
                pass


class RosHarness:
    """One rclpy Context, its executor spinning in the background, and its nodes."""

    def __init__(self):
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor

        self._rclpy = rclpy
        self.context = Context()
        rclpy.init(context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.nodes: list = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, name='ros-harness-spin', daemon=True)
        self._thread.start()

    def _spin(self):
        while not self._stop.is_set() and self.context.ok():
            self.executor.spin_once(timeout_sec=0.05)

    def node(self, name: str, **kwargs):
        """Return a node in this test's context, spun by the background executor."""
        node = self._rclpy.create_node(name, context=self.context, **kwargs)
        self.nodes.append(node)
        self.executor.add_node(node)
        return node

    def in_executor(self, request):
        """
        ``request()`` (an action client's ``*_async`` call) from the executor's thread; its future.

        rclpy's ActionClient files a request only after sending it: sent from another
        thread, a quick answer (a refusal) can be handled in between and is dropped
        ("Ignoring unexpected goal response"), and the future never completes.
        """
        task = self.executor.create_task(request)
        self.wait_until(task.done, 10.0, 'the request to be sent')
        return task.result()

    def send_goal(self, client, goal, **kwargs):
        return self.in_executor(lambda: client.send_goal_async(goal, **kwargs))

    def collect(self, node, msg_type, topic: str, qos=10) -> MessageCollector:
        return MessageCollector(node, msg_type, topic, qos)

    def wait_for_message(
        self,
        node,
        msg_type,
        topic: str,
        timeout: float = 10.0,
        predicate: Callable[[Any], bool] = lambda m: True,
        qos=10,
    ):
        """Subscribe, wait for the first message that fits, unsubscribe."""
        collector = self.collect(node, msg_type, topic, qos)
        try:
            return collector.wait_for(predicate, timeout)
        finally:
            node.destroy_subscription(collector.subscription)

    @staticmethod
    def wait_until(
        condition: Callable[[], bool], timeout: float, what: str, period: float = 0.05
    ) -> None:
        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                raise AssertionError(f'timed out after {timeout} s waiting for {what}')
            time.sleep(period)

    def close(self):
        self._stop.set()
        self._thread.join(timeout=5)
        for node in self.nodes:
            self.executor.remove_node(node)
            node.destroy_node()
        self.executor.shutdown()
        self.context.try_shutdown()


@pytest.fixture
def ros():
    harness = RosHarness()
    try:
        yield harness
    finally:
        harness.close()


# --------------------------------------------------------------------------- node processes


def node_executable(package: str, executable: str) -> pathlib.Path:
    """Where ``ros2 run package executable`` would find the node: <prefix>/lib/<package>/."""
    from ament_index_python.packages import get_package_prefix

    path = pathlib.Path(get_package_prefix(package), 'lib', package, executable)
    if not os.access(path, os.X_OK):
        raise FileNotFoundError(f'no executable {executable} in package {package} ({path})')
    return path


def node_command(package: str, executable: str, *, remaps=(), **parameters) -> list:
    """
    Return the command line of a node executable with ROS arguments.

    ``remaps`` are ``from:=to`` rules (``-r``); each keyword is a parameter (``-p
    name:=value``), a string as it is, a bool as true/false, a list as [a,b].
    """
    ros_args = [arg for rule in remaps for arg in ('-r', rule)]
    for name, value in parameters.items():
        ros_args += ['-p', f'{name}:={_parameter_text(value)}']
    return [node_executable(package, executable), *(['--ros-args', *ros_args] if ros_args else [])]


# The small closed-loop mission of the tests: the demo on lab_small, 4 herders, 1 sheep.
SMALL_MISSION = ('--map', 'lab_small', '--herders', '4', '--sheep', '1')


def demo_command(*options: str) -> list[str]:
    """Return the demo's command line (herding_bringup herding_demo) with ``options``."""
    return [str(node_executable('herding_bringup', 'herding_demo')), *options]


def _parameter_text(value) -> str:
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, (list, tuple)):
        return '[' + ','.join(_parameter_text(v) for v in value) + ']'
    return str(value)


class NodeProcess:
    """A node executable in a subprocess of its own, its output in a log file."""

    def __init__(
        self,
        name: str,
        argv: Iterable[str],
        log_path: pathlib.Path,
        env: Optional[dict] = None,
        stop_timeout: float = 10.0,
    ):
        self.name = name
        self.stop_timeout = stop_timeout
        self.argv = [str(a) for a in argv]
        self.log_path = log_path
        self.returncode: Optional[int] = None
        self.needed_kill = False
        full_env = dict(os.environ)
        full_env.update(env or {})
        full_env['PYTHONUNBUFFERED'] = '1'
        self._log = open(log_path, 'wb')
        # A session of its own: the Ctrl-C of a developer running pytest is not sent to
        # it twice, and a stuck process can be killed with everything it started.
        self.popen = subprocess.Popen(
            self.argv,
            stdout=self._log,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            env=full_env,
            start_new_session=True,
        )

    @property
    def running(self) -> bool:
        return self.popen.poll() is None

    def log(self) -> str:
        return self.log_path.read_text(errors='replace')

    def wait_for_log(self, text: str, timeout: float = 20.0) -> None:
        deadline = time.monotonic() + timeout
        while text not in self.log():
            if not self.running:
                raise AssertionError(
                    f'{self.name} exited ({self.popen.returncode}) before logging {text!r}'
                )
            if time.monotonic() > deadline:
                raise AssertionError(f'{self.name} did not log {text!r} within {timeout} s')
            time.sleep(0.05)

    def stop(self) -> int:
        """SIGINT, as Ctrl-C would send; SIGKILL if it has not exited after ``stop_timeout`` s."""
        if self.running:
            self.popen.send_signal(signal.SIGINT)
            try:
                self.popen.wait(self.stop_timeout)
            except subprocess.TimeoutExpired:
                self.needed_kill = True
                # Our nodes dump every thread's stack to their log on SIGUSR1: where it hangs.
                self.popen.send_signal(signal.SIGUSR1)
                time.sleep(1.0)
                os.killpg(self.popen.pid, signal.SIGKILL)
                self.popen.wait(5)
        self.returncode = self.popen.returncode
        self._log.close()
        return self.returncode

    def status(self) -> str:
        if self.running:
            return 'running'
        if self.needed_kill:
            return 'killed: did not exit within the SIGINT timeout'
        return f'exit code {self.popen.returncode}'


_processes_key = pytest.StashKey[list]()


def attach_process(item, process: NodeProcess) -> None:
    """Show ``process``'s log in ``item``'s report if the test fails."""
    item.stash.setdefault(_processes_key, []).append(process)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if report.failed:
        for process in item.stash.get(_processes_key, []):
            report.sections.append(
                (
                    f'node process {process.name} ({process.status()}): {process.log_path}',
                    process.log() or '(no output)',
                )
            )


@pytest.fixture
def launch(request, tmp_path):
    """
    Start node processes for this test; each is stopped with SIGINT afterwards.

    ``launch(argv, name=..., env=..., stop_timeout=...)`` returns a :class:`NodeProcess`. A
    process that does not exit on SIGINT fails the test at teardown, as a node that ignores
    Ctrl-C is a bug.
    """
    started: list[NodeProcess] = []

    def start(
        argv, name: Optional[str] = None, env: Optional[dict] = None, stop_timeout: float = 10.0
    ) -> NodeProcess:
        argv = [str(a) for a in argv]
        name = name or pathlib.Path(argv[0]).name
        process = NodeProcess(
            name, argv, tmp_path / f'{name}-{len(started)}.log', env, stop_timeout
        )
        started.append(process)
        attach_process(request.node, process)
        return process

    yield start
    stuck = [p.name for p in started if (p.stop(), p.needed_kill)[1]]
    if stuck:
        pytest.fail(f'node process(es) {stuck} did not exit on SIGINT')


def python_node(script: pathlib.Path, *args) -> list[str]:
    """Argv for a node written as a plain Python script, run by this interpreter."""
    return [sys.executable, str(script), *map(str, args)]
