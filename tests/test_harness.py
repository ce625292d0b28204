"""The node-test harness itself: isolation, clean shutdown, logs in failure reports."""

import fcntl
import os
import pathlib
import textwrap
import time

from herding_msgs.msg import Phase
from ros_harness import python_node

ECHO = pathlib.Path(__file__).parent / 'nodes' / 'interface_echo.py'
TESTS_DIR = pathlib.Path(__file__).parent


def test_run_holds_its_own_domain_and_stays_on_this_machine():
    domain_id = int(os.environ['ROS_DOMAIN_ID'])
    assert 1 <= domain_id <= 100
    assert os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    # The lock that reserves the domain for this run is held: a second claim fails.
    lock_path = pathlib.Path('/tmp') / f'herding-ros-domain-{domain_id}.lock'
    with open(lock_path, 'w') as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            pass
        else:
            raise AssertionError(f'domain {domain_id} is not reserved for this run')


def test_node_process_exits_cleanly_on_sigint(launch):
    echo = launch(python_node(ECHO), name='interface_echo')
    echo.wait_for_log('interface echo ready', timeout=30)
    assert echo.stop() == 0
    assert not echo.needed_kill
    assert 'interface echo shutting down' in echo.log()


def _ping_until(ros, node, seconds: float):
    """Return the echoed Phase message, or None if no echo came back within ``seconds``."""
    pub = node.create_publisher(Phase, 'roundtrip/Phase/ping', 10)
    pongs = ros.collect(node, Phase, 'roundtrip/Phase/pong')
    sent = Phase(phase=Phase.HERDING, step=7, reason='isolation')
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        pub.publish(sent)
        try:
            return pongs.wait_for(lambda m: m == sent, timeout=0.25)
        except AssertionError:
            continue
    return None


def test_a_node_in_another_domain_is_not_heard(ros, launch):
    other_domain = str(int(os.environ['ROS_DOMAIN_ID']) % 100 + 101)
    echo = launch(python_node(ECHO), name='echo_other_domain', env={'ROS_DOMAIN_ID': other_domain})
    echo.wait_for_log('interface echo ready', timeout=30)
    node = ros.node('isolation_probe')
    assert _ping_until(ros, node, seconds=3.0) is None
    # Same probe, same domain: answered. So the silence above was the domain's doing.
    same = launch(python_node(ECHO), name='echo_same_domain')
    same.wait_for_log('interface echo ready', timeout=30)
    assert _ping_until(ros, node, seconds=15.0) is not None


def test_failure_report_shows_the_node_log_and_sigint_is_enforced(pytester, monkeypatch):
    monkeypatch.setenv(
        'PYTHONPATH', os.pathsep.join([str(TESTS_DIR), os.environ.get('PYTHONPATH', '')])
    )
    pytester.makeconftest('pytest_plugins = ["ros_harness"]')
    pytester.makepyfile(
        test_inner=textwrap.dedent("""
        import sys

        NODE = [sys.executable, "-c",
                "import time; print('marker from the node process', flush=True); time.sleep(60)"]
        STUBBORN = [sys.executable, "-c",
                    "import signal, time; signal.signal(signal.SIGINT, signal.SIG_IGN); "
                    "print('ignoring SIGINT', flush=True); time.sleep(60)"]

        def test_fails_with_a_node_running(launch):
            node = launch(NODE, name="marker_node")
            node.wait_for_log("marker from the node process")
            assert False, "deliberate failure"

        def test_node_ignoring_sigint(launch):
            node = launch(STUBBORN, name="stubborn_node", stop_timeout=1.0)
            node.wait_for_log("ignoring SIGINT")
    """)
    )
    result = pytester.runpytest_subprocess('-p', 'no:cacheprovider', timeout=120)
    output = result.stdout.str()
    result.assert_outcomes(failed=1, passed=1, errors=1)
    assert 'node process marker_node' in output
    assert 'marker from the node process' in output
    assert 'did not exit on SIGINT' in output
    assert 'stubborn_node' in output
