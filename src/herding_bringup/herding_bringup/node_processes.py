"""
Node processes of a local bringup.

Start each in a session of its own, stop them all cleanly, and say which ended without being asked
to, with its own last error line.

Every node writes its output to ``<log_dir>/<name>.log``. Each runs in a new session (so
Ctrl-C at the terminal reaches only the demo, which stops the nodes in order), gets SIGINT
when the demo dies however it dies (Linux's PR_SET_PDEATHSIG), and may run at a lower CPU
priority (the simulation stands in for machines of its own and must not starve the
planner).
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass
import fcntl
import os
import pathlib
import random
import re
import signal
import subprocess
import tempfile
import time

PR_SET_PDEATHSIG = 1  # linux/prctl.h
STOP_TIMEOUT = 10.0  # [s] a node gets to end after SIGINT before it is killed
# What a node's last words look like when it fails: an exception, our 'cannot start', a
# ROS error log line.
_ERROR_LINE = re.compile(r'(Error|Exception|cannot start|\[ERROR\]|error:)')


def free_domain_id(ids=range(101, 201)):
    """
    Return a ROS_DOMAIN_ID no other demo or test run on this machine holds, and its lock.

    The lock file is held while it stays open. The node-test harness takes its ids from
    1..100.
    """
    for domain in random.sample(list(ids), len(ids)):
        lock = open(pathlib.Path(tempfile.gettempdir()) / f'herding-ros-domain-{domain}.lock', 'w')
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return domain, lock
        except OSError:
            lock.close()
    raise RuntimeError(f'no free ROS_DOMAIN_ID in {ids.start}..{ids.stop - 1}')


def executable(package: str, name: str) -> str:
    """Where ``ros2 run package name`` finds the node's executable."""
    from ament_index_python.packages import get_package_prefix

    return str(pathlib.Path(get_package_prefix(package), 'lib', package, name))


def stop_with_parent() -> None:
    """
    In a node's process before it runs.

    SIGINT (a clean stop) when the demo dies, even by SIGKILL, so that no node is left running
    without it.
    """
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGINT)
    except (OSError, AttributeError):
        pass  # not Linux: the demo's own stop() is all there is


def _before_node(niceness: int):
    """
    Prepare a node's process before it runs (in its new session).

    It stops with the demo, and its priority is lowered by ``niceness``. With Linux's
    autogroups (each session one scheduling group) a process's own nice value orders it only
    within its session, so the session's group is niced as well (raising either back needs
    privileges).
    """

    def prepare() -> None:
        stop_with_parent()
        if niceness:
            os.nice(niceness)
            try:
                pathlib.Path('/proc/self/autogroup').write_text(f'{niceness}\n')
            except OSError:
                pass  # no autogroups here: the process's nice value is all there is

    return prepare


@dataclass(frozen=True)
class Death:
    """A node that ended without being asked to."""

    name: str
    exit_code: int
    error_line: str  # the node's own last error line, or its last line
    log: pathlib.Path

    def __str__(self) -> str:
        said = f': {self.error_line}' if self.error_line else ''
        return f'{self.name} (exit {self.exit_code}){said} [log: {self.log}]'


def last_error_line(log: pathlib.Path) -> str:
    """Return the last line of a node's log that reads like an error (else its last line)."""
    try:
        lines = [
            line.strip() for line in log.read_text(errors='replace').splitlines() if line.strip()
        ]
    except OSError:
        return ''
    errors = [line for line in lines if _ERROR_LINE.search(line)]
    return (errors or lines or [''])[-1]


class Processes:
    """The node processes of a demo run, each with its log file."""

    def __init__(self, log_dir: pathlib.Path):
        self.log_dir = log_dir
        self.running: list[tuple[str, subprocess.Popen]] = []
        self.retired: set[str] = set()

    def start(self, name: str, argv: list[str], niceness: int = 0) -> None:
        log = open(self.log_dir / f'{name}.log', 'wb')
        popen = subprocess.Popen(
            argv,
            stdout=log,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            env=dict(os.environ, PYTHONUNBUFFERED='1'),
            start_new_session=True,
            preexec_fn=_before_node(niceness),
        )
        self.running.append((name, popen))

    def dead(self) -> list[Death]:
        """Return the processes that ended without being asked to."""
        return [
            Death(
                name,
                p.returncode,
                last_error_line(self.log_dir / f'{name}.log'),
                self.log_dir / f'{name}.log',
            )
            for name, p in self.running
            if p.poll() is not None and name not in self.retired
        ]

    def retire(self, name: str) -> None:
        """Stop one process (SIGINT, as Ctrl-C would) without waiting for it; not a death."""
        self.retired.add(name)
        for running_name, popen in self.running:
            if running_name == name and popen.poll() is None:
                popen.send_signal(signal.SIGINT)

    def stop(self) -> None:
        for _, popen in self.running:
            if popen.poll() is None:
                popen.send_signal(signal.SIGINT)
        deadline = time.monotonic() + STOP_TIMEOUT
        for _, popen in self.running:
            try:
                popen.wait(max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                os.killpg(popen.pid, signal.SIGKILL)
                popen.wait(5)


def describe(deaths: list[Death]) -> str:
    return '; '.join(str(d) for d in deaths)
