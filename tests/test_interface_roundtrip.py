"""
Every herding_msgs interface travels intact between two processes over DDS.

The other process is tests/nodes/interface_echo.py. Messages go out and come back
unchanged; services and actions are checked in both directions against samples
that both processes build from the same seeds (tests/interface_samples.py).
"""

import pathlib
import time

from action_msgs.msg import GoalStatus
from interface_samples import interface_class, interface_names, sample
import pytest
from rclpy.action import ActionClient
from ros_harness import attach_process, NodeProcess, python_node

PACKAGE = 'herding_msgs'
INTERFACES = interface_names(PACKAGE)
ECHO = pathlib.Path(__file__).parent / 'nodes' / 'interface_echo.py'


def test_package_has_the_interfaces_the_system_needs():
    # The round-trip tests below are generated from this list; an empty or shrunken
    # list would make them vacuous.
    assert {'Phase', 'TeamWaypoints', 'CageStatus', 'SheepCage', 'WheelSpeeds'} <= set(
        INTERFACES['msg']
    )
    assert 'Herd' in INTERFACES['action']
    assert 'DeclareHerderFailed' in INTERFACES['srv']


@pytest.fixture(scope='module')
def echo_process(tmp_path_factory):
    process = NodeProcess(
        'interface_echo',
        python_node(ECHO, PACKAGE),
        tmp_path_factory.mktemp('echo') / 'interface_echo.log',
    )
    try:
        process.wait_for_log('interface echo ready', timeout=30)
        yield process
    finally:
        process.stop()
    assert process.returncode == 0, process.log()


@pytest.fixture
def echo(request, echo_process):
    attach_process(request.node, echo_process)
    assert echo_process.running, 'the echo node has exited'
    return echo_process


@pytest.mark.parametrize('name', INTERFACES['msg'])
def test_message_round_trip(ros, echo, name):
    msg_type = interface_class(PACKAGE, 'msg', name)
    sent = sample(msg_type, 'message')
    assert sent != msg_type(), 'the sample must differ from the default message'

    node = ros.node(f'roundtrip_{name.lower()}')
    pub = node.create_publisher(msg_type, f'roundtrip/{name}/ping', 10)
    pongs = ros.collect(node, msg_type, f'roundtrip/{name}/pong')
    ros.wait_until(
        lambda: pub.get_subscription_count() > 0 and pongs.subscription.get_publisher_count() > 0,
        timeout=15,
        what=f'the echo node to match roundtrip/{name}',
    )
    # Discovery of the echo's publisher by our subscriber may lag the match seen here,
    # so publish until the answer arrives.
    deadline = time.monotonic() + 15
    while True:
        pub.publish(sent)
        try:
            received = pongs.wait_for(timeout=0.5)
            break
        except AssertionError:
            if time.monotonic() > deadline:
                raise
    assert received == sent


@pytest.mark.parametrize('name', INTERFACES['srv'])
def test_service_round_trip(ros, echo, name):
    srv_type = interface_class(PACKAGE, 'srv', name)
    node = ros.node(f'roundtrip_{name.lower()}_client')
    client = node.create_client(srv_type, f'roundtrip/{name}')
    assert client.wait_for_service(timeout_sec=15), f'service roundtrip/{name} not found'

    future = client.call_async(sample(srv_type.Request, 'request'))
    ros.wait_until(future.done, timeout=15, what=f'the roundtrip/{name} response')
    expected = sample(srv_type.Response, 'response')
    assert expected != srv_type.Response()
    assert future.result() == expected


def _run_goal(ros, client, goal, feedback):
    send = ros.send_goal(client, goal, feedback_callback=lambda fb: feedback.append(fb.feedback))
    ros.wait_until(send.done, timeout=15, what='the goal to be accepted or rejected')
    goal_handle = send.result()
    assert goal_handle.accepted
    result = ros.in_executor(goal_handle.get_result_async)
    ros.wait_until(result.done, timeout=15, what='the action result')
    return result.result()


@pytest.mark.parametrize('name', INTERFACES['action'])
def test_action_round_trip(ros, echo, name):
    action_type = interface_class(PACKAGE, 'action', name)
    node = ros.node(f'roundtrip_{name.lower()}_action_client')
    client = ActionClient(node, action_type, f'roundtrip/{name}')
    assert client.wait_for_server(timeout_sec=15), f'action server roundtrip/{name} not found'

    feedback = []
    outcome = _run_goal(ros, client, sample(action_type.Goal, 'goal'), feedback)
    assert outcome.status == GoalStatus.STATUS_SUCCEEDED
    assert outcome.result == sample(action_type.Result, 'result')
    assert sample(action_type.Feedback, 'feedback') in feedback

    # The server compares the goal field by field: a different goal is aborted.
    outcome = _run_goal(ros, client, action_type.Goal(), [])
    assert outcome.status == GoalStatus.STATUS_ABORTED
    client.destroy()
