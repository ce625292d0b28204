"""The mocap bridge node over DDS: kinematics, phases, the LED and the watchdog."""

import math
import re
import signal
import time

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped, TwistStamped
from herding_common.qos import PLAN_QOS
from herding_msgs.msg import BridgeStatus, Phase, TeamWaypoints, WheelSpeeds
from node_io import phase_msg, pose_msg, Streamer, waypoints_msg
import numpy as np
import pytest
from rclpy.qos import qos_profile_sensor_data
from ros_harness import node_command
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Bool, ColorRGBA


def bridge_command(robot: str, **parameters) -> list:
    """Return the command line of ``robot``'s bridge, the node mocap_bridge_<robot>."""
    return node_command(
        'herding_bridge',
        'mocap_bridge',
        remaps=[f'__node:=mocap_bridge_{robot}'],
        robot_names=[robot],
        **parameters,
    )


@pytest.fixture
def bridge(launch):
    # No start-up hold: these tests time what follows the first phase flag (the hold has its
    # own test).
    process = launch(
        bridge_command(
            'h0',
            wheel_radius=0.05,
            base_radius=0.1,
            max_speed=0.2,
            startup_hold=0.0,
        )
    )
    return process


def herd_towards(
    node,
    robot: str,
    step: int,
    make_pose=None,
    target=(3.0, 1.0),
    namespace: str = '',
    make_phase=None,
) -> None:
    """
    Stream what a herding robot gets.

    Its pose (by default still at (1, 1)), a phase flag (by default HERDING of ``step``) and
    that step's waypoint, on the topics of ``namespace``.
    """
    Streamer(
        node,
        PoseStamped,
        f'{namespace}/vicon/{robot}/{robot}',
        100.0,
        make_pose or (lambda: pose_msg(node, 1.0, 1.0, 0.0)),
        qos_profile_sensor_data,
    )
    Streamer(
        node,
        Phase,
        f'{namespace}/herding/phase',
        10.0,
        make_phase or (lambda: phase_msg(node, Phase.HERDING, step)),
        PLAN_QOS,
    )
    Streamer(
        node,
        TeamWaypoints,
        f'{namespace}/herding/waypoints',
        2.0,
        lambda: waypoints_msg(node, step, {robot: target}),
        PLAN_QOS,
    )


def test_drives_to_its_waypoint_in_the_body_frame_and_stops_on_bad_poses(ros, bridge):
    node = ros.node('bridge_test')
    state = {
        'pose': (1.0, 1.0, math.pi / 2),
        'phase': Phase.HERDING,
        'send_pose': True,
        'nan': False,
    }

    def make_pose():
        if not state['send_pose']:
            return None
        msg = pose_msg(node, *state['pose'])
        if state['nan']:
            msg.pose.position.x = math.nan
        return msg

    Streamer(node, PoseStamped, '/vicon/h0/h0', 100.0, make_pose, qos_profile_sensor_data)
    Streamer(
        node, Phase, '/herding/phase', 10.0, lambda: phase_msg(node, state['phase'], 7), PLAN_QOS
    )
    Streamer(
        node,
        TeamWaypoints,
        '/herding/waypoints',
        2.0,
        lambda: waypoints_msg(node, 7, {'h9': (0.0, 0.0), 'h0': (3.0, 1.0)}),
        PLAN_QOS,
    )
    cmds = ros.collect(node, TwistStamped, '/h0/cmd_vel')
    wheels = ros.collect(node, WheelSpeeds, '/h0/wheel_speeds')
    leds = ros.collect(node, ColorRGBA, '/h0/led', PLAN_QOS)

    moving = lambda m: abs(m.twist.linear.y) > 0.1  # noqa: E731
    cmd = cmds.wait_for(moving, timeout=30)
    # Facing world +y, a world +x move of 0.2 m/s (capped) is body -y; heading 0 is held.
    assert cmd.header.frame_id == 'h0/base_link'
    assert cmd.twist.linear.x == pytest.approx(0.0, abs=1e-9)
    assert cmd.twist.linear.y == pytest.approx(-0.2)
    assert cmd.twist.angular.z < 0
    wheel = wheels.wait_for(lambda m: abs(m.speeds[0]) > 1.0)
    a = np.radians([90.0, 210.0, 330.0])
    expected = (-np.sin(a) * 0.0 + np.cos(a) * -0.2 + 0.1 * cmd.twist.angular.z) / 0.05
    np.testing.assert_allclose(wheel.speeds, expected, atol=1e-6)
    leds.wait_for(lambda m: (m.r, m.g, m.b) == (0.0, 1.0, 0.0))

    # An occluded (NaN) pose: zero at once.
    state['nan'] = True
    t0 = time.monotonic()
    cmds.wait_for(lambda m: m.twist.linear.y == 0.0 and time.monotonic() >= t0, timeout=5)
    assert time.monotonic() - t0 < 0.2 + 0.3  # 200 ms, plus DDS and scheduling on a loaded machine
    leds.wait_for(lambda m: (m.r, m.g, m.b) == (1.0, 0.0, 1.0))
    state['nan'] = False
    cmds.wait_for(moving, timeout=5)

    # The pose stream stops: the watchdog stops the robot after pose_timeout (0.1 s).
    state['send_pose'] = False
    t0 = time.monotonic()
    n = len(cmds.messages)
    cmds.wait_for(lambda m: m.twist.linear.y == 0.0, timeout=5, since=n)
    assert time.monotonic() - t0 < 0.2 + 0.3
    bridge.wait_for_log('pose is stale')
    state['send_pose'] = True
    cmds.wait_for(moving, timeout=5)

    # REPULSION: the herders hold still.
    state['phase'] = Phase.REPULSION
    n = len(cmds.messages)
    cmds.wait_for(lambda m: m.twist.linear.y == 0.0, timeout=5, since=n)
    leds.wait_for(lambda m: (m.r, m.g, m.b) == (1.0, 0.0, 0.0))


def test_stale_plan_stops_the_robot(ros, bridge):
    node = ros.node('bridge_plan_test')
    state = {'phase': True}
    herd_towards(
        node,
        'h0',
        3,
        target=(1.0, 2.0),
        make_phase=lambda: phase_msg(node, Phase.HERDING, 3) if state['phase'] else None,
    )
    cmds = ros.collect(node, TwistStamped, '/h0/cmd_vel')
    cmds.wait_for(lambda m: m.twist.linear.y > 0.1, timeout=30)
    state['phase'] = False  # the planner is gone
    n = len(cmds.messages)
    cmds.wait_for(lambda m: m.twist.linear.y == 0.0, timeout=5, since=n)
    bridge.wait_for_log('no phase flag has arrived')
    # A hundred more poses while it is stopped, the fault's age ticking up: one fault, one line
    # (a line again only when the fault changes, e.g. a pose late on a busy machine and back).
    time.sleep(1.0)
    log = bridge.log()
    faults = [
        re.sub(r'\d+(\.\d+)?', '#', line.split('stopping: ', 1)[1])
        for line in log.splitlines()
        if 'stopping: ' in line
    ]
    lost = [f for f in faults if f.startswith('no phase flag has arrived')]
    assert lost and all(a != b for a, b in zip(faults, faults[1:])), log[-2000:]


def test_a_herding_step_the_planner_fails_to_end_stops_after_its_duration(ros, bridge):
    node = ros.node('bridge_expiry_test')
    # Step 6, HERDING for 0.6 s, re-sent at 10 Hz by a planner that never moves on.
    herd_towards(node, 'h0', 6, make_phase=lambda: phase_msg(node, Phase.HERDING, 6, 0.6))
    cmds = ros.collect(node, TwistStamped, '/h0/cmd_vel')
    leds = ros.collect(node, ColorRGBA, '/h0/led', PLAN_QOS)
    first = cmds.wait_for(lambda m: m.twist.linear.x > 0.1, timeout=30)
    n = len(cmds.messages)
    last = cmds.wait_for(lambda m: m.twist.linear.x == 0.0, timeout=5, since=n)
    driven = stamp_of(last) - stamp_of(first)
    assert 0.3 < driven < 0.6 + 0.1 + 0.3, driven  # duration + grace, plus DDS on a loaded machine
    leds.wait_for(lambda m: (m.r, m.g, m.b) == (1.0, 0.0, 0.0), timeout=5)  # the repulsion colour
    bridge.wait_for_log('herding step 6 has run its 0.60 s')
    time.sleep(0.5)
    assert all(m.twist.linear.x == 0.0 for m in cmds.received()[n:][-20:])  # and it stays still


def stamp_of(msg) -> float:
    return msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec


def test_a_cut_link_stops_a_sim_time_bridge_although_its_clock_stops_too(ros, launch):
    # Under use_sim_time the bridge's clock is /clock: when the link to the mocap host is
    # cut, clock and poses stop together and no stamp ever looks old. The wall-time link
    # watchdog stops the wheels anyway.
    bridge = launch(
        bridge_command(
            'h0',
            use_sim_time=True,
        )
    )
    node = ros.node('bridge_link_test')
    state = {'link': True, 't': 100.0}

    def clock():
        if not state['link']:
            return None
        state['t'] += 0.01
        return Clock(clock=Time(sec=int(state['t']), nanosec=int(state['t'] % 1 * 1e9)))

    def stamp():
        return Time(sec=int(state['t']), nanosec=int(state['t'] % 1 * 1e9))

    Streamer(node, Clock, '/clock', 100.0, clock)
    Streamer(
        node,
        PoseStamped,
        '/vicon/h0/h0',
        100.0,
        lambda: pose_msg(node, 1.0, 1.0, 0.0, stamp()) if state['link'] else None,
        qos_profile_sensor_data,
    )

    def phase():
        if not state['link']:
            return None
        msg = phase_msg(node, Phase.HERDING, 3)
        msg.header.stamp = stamp()  # on the simulated clock, as the planner's are
        return msg

    Streamer(node, Phase, '/herding/phase', 10.0, phase, PLAN_QOS)
    Streamer(
        node,
        TeamWaypoints,
        '/herding/waypoints',
        2.0,
        lambda: waypoints_msg(node, 3, {'h0': (1.0, 2.0)}),
        PLAN_QOS,
    )
    cmds = ros.collect(node, TwistStamped, '/h0/cmd_vel')
    cmds.wait_for(lambda m: m.twist.linear.y > 0.1, timeout=30)
    state['link'] = False
    t0 = time.monotonic()
    n = len(cmds.messages)
    cmds.wait_for(lambda m: m.twist.linear.y == 0.0, timeout=5, since=n)
    assert time.monotonic() - t0 < 0.2 + 0.3  # 200 ms, plus DDS and scheduling on a loaded machine
    bridge.wait_for_log('no pose has arrived')


@pytest.mark.parametrize('stop_signal', [signal.SIGINT, signal.SIGTERM])
def test_a_stopped_bridge_leaves_its_wheels_at_zero(ros, bridge, stop_signal):
    # SIGTERM is what systemd sends by default, SIGINT what Ctrl-C sends.
    node = ros.node('bridge_stop_test')
    herd_towards(node, 'h0', 5)
    wheels = ros.collect(node, WheelSpeeds, '/h0/wheel_speeds')
    cmds = ros.collect(node, TwistStamped, '/h0/cmd_vel')
    wheels.wait_for(lambda m: max(map(abs, m.speeds)) > 1.0, timeout=30)
    n = len(wheels.messages)
    bridge.popen.send_signal(stop_signal)
    assert bridge.popen.wait(10) == 0
    wheels.wait_for(lambda m: not any(m.speeds), timeout=5, since=n)
    time.sleep(0.5)  # anything still in flight has arrived
    assert not any(wheels.received()[-1].speeds)
    last = cmds.received()[-1].twist
    assert (last.linear.x, last.linear.y, last.angular.z) == (0.0, 0.0, 0.0)
    assert 'stopping: the bridge is shutting down' in bridge.log()


def test_refuses_to_start_without_robot_names(launch):
    process = launch(node_command('herding_bridge', 'mocap_bridge'))
    process.popen.wait(30)
    assert process.popen.returncode == 2
    assert 'robot_names is empty' in process.log()


def test_refuses_a_pose_topic_that_is_not_one_per_robot(launch):
    process = launch(
        node_command('herding_bridge', 'mocap_bridge', robot_names=['h0'], pose_topic='/vicon/all')
    )
    process.popen.wait(30)
    assert process.popen.returncode == 2
    assert 'pose_topic must contain {name}' in process.log()


def test_a_bridge_in_a_namespace_works_on_that_namespace_s_topics_only(ros, launch):
    # A second herding system on the same domain: every name resolves in its namespace,
    # the operator stop of the system in the root namespace included.
    bridge = launch(
        node_command(
            'herding_bridge',
            'mocap_bridge',
            remaps=['__ns:=/team_b', '__node:=mocap_bridge_h0'],
            robot_names=['h0'],
            startup_hold=0.0,
        )
    )
    node = ros.node('bridge_namespace_test')
    herd_towards(node, 'h0', 4, namespace='/team_b')
    cmds = ros.collect(node, TwistStamped, '/team_b/h0/cmd_vel')
    statuses = ros.collect(node, BridgeStatus, '/team_b/h0/bridge_status')
    root_cmds = ros.collect(node, TwistStamped, '/h0/cmd_vel')
    driving = lambda m: m.twist.linear.x > 0.1  # noqa: E731
    cmds.wait_for(driving, timeout=30)
    statuses.wait_for(lambda m: m.driving, timeout=5)

    other_stop = node.create_publisher(Bool, '/herding/operator_stop', PLAN_QOS)
    other_stop.publish(Bool(data=True))
    time.sleep(1.0)
    recent = cmds.received()[-20:]
    assert recent and all(driving(m) for m in recent)  # the other system's stop is not ours

    stop = node.create_publisher(Bool, '/team_b/herding/operator_stop', PLAN_QOS)
    stop.publish(Bool(data=True))
    n = len(cmds.messages)
    cmds.wait_for(lambda m: m.twist.linear.x == 0.0, timeout=5, since=n)
    bridge.wait_for_log('operator stop on /team_b/herding/operator_stop')
    assert not root_cmds.received()
    ros.wait_until(
        lambda: '/team_b/mocap_bridge_h0' in node.get_fully_qualified_node_names(),
        5,
        'the bridge in the node graph',
    )


def test_a_restarted_bridge_rejoins_by_itself(ros, launch):
    # The waypoints are sent once, before the restart: the new bridge gets them because
    # they are transient-local, and drives again without anyone re-sending anything.
    argv = bridge_command('h0')
    node = ros.node('bridge_restart_test')
    Streamer(
        node,
        PoseStamped,
        '/vicon/h0/h0',
        100.0,
        lambda: pose_msg(node, 1.0, 1.0, 0.0),
        qos_profile_sensor_data,
    )
    Streamer(
        node, Phase, '/herding/phase', 10.0, lambda: phase_msg(node, Phase.HERDING, 4), PLAN_QOS
    )
    waypoints = node.create_publisher(TeamWaypoints, '/herding/waypoints', PLAN_QOS)
    waypoints.publish(waypoints_msg(node, 4, {'h0': (1.0, 2.0)}))
    cmds = ros.collect(node, TwistStamped, '/h0/cmd_vel')
    first = launch(argv, name='bridge_first')
    cmds.wait_for(lambda m: m.twist.linear.y > 0.1, timeout=30)
    assert first.stop() == 0
    n = len(cmds.messages)
    launch(argv, name='bridge_restarted')
    cmds.wait_for(lambda m: m.twist.linear.y > 0.1, timeout=30, since=n)


def test_an_operator_stop_holds_every_wheel_until_it_is_released(ros, bridge):
    node = ros.node('bridge_operator_stop_test')
    herd_towards(node, 'h0', 8)
    cmds = ros.collect(node, TwistStamped, '/h0/cmd_vel')
    leds = ros.collect(node, ColorRGBA, '/h0/led', PLAN_QOS)
    statuses = ros.collect(node, BridgeStatus, '/h0/bridge_status')
    diagnostics = ros.collect(node, DiagnosticArray, '/diagnostics')
    stop = node.create_publisher(Bool, '/herding/operator_stop', PLAN_QOS)
    driving = lambda m: m.twist.linear.x > 0.1  # noqa: E731
    cmds.wait_for(driving, timeout=30)

    # The planner goes on commanding HERDING; the operator's stop wins.
    stop.publish(Bool(data=True))
    n = len(cmds.messages)
    cmds.wait_for(lambda m: m.twist.linear.x == 0.0, timeout=5, since=n)
    leds.wait_for(lambda m: (m.r, m.g, m.b) == (1.0, 0.0, 1.0))
    statuses.wait_for(lambda m: 'operator stop' in m.fault and not m.driving, timeout=5)
    bridge.wait_for_log('operator stop on /herding/operator_stop')
    report = diagnostics.wait_for(
        lambda a: any(
            kv.key == 'operator stop' and kv.value == 'True' for s in a.status for kv in s.values
        ),
        timeout=5,
    )
    assert report.status[0].level == DiagnosticStatus.WARN and report.status[0].hardware_id == 'h0'
    n = len(cmds.received())
    time.sleep(0.5)
    held = cmds.received()[n:]
    assert held and all(m.twist.linear.x == 0.0 for m in held)

    stop.publish(Bool(data=False))
    n = len(cmds.messages)
    cmds.wait_for(driving, timeout=5, since=n)
    leds.wait_for(lambda m: (m.r, m.g, m.b) == (0.0, 1.0, 0.0), since=len(leds.received()))


def test_a_bridge_that_starts_while_the_operator_stop_is_set_does_not_drive(ros, launch):
    node = ros.node('bridge_operator_stop_latched_test')
    stop = node.create_publisher(Bool, '/herding/operator_stop', PLAN_QOS)
    stop.publish(Bool(data=True))  # latched: the bridge below gets it when it joins
    herd_towards(node, 'h1', 2)
    statuses = ros.collect(node, BridgeStatus, '/h1/bridge_status')
    cmds = ros.collect(node, TwistStamped, '/h1/cmd_vel')
    late = launch(
        bridge_command(
            'h1',
        )
    )
    statuses.wait_for(lambda m: 'operator stop' in m.fault, timeout=30)
    time.sleep(1.0)
    commands = cmds.received()
    assert commands and all(m.twist.linear.x == 0.0 for m in commands)
    assert late.running


def test_a_bridge_that_starts_into_a_running_plan_holds_its_startup_time_first(ros, launch):
    # The latched operator stop may arrive after the first pose and phase flag (the test above
    # saw it 16 ms after a first driving command): a new bridge holds startup_hold first.
    node = ros.node('bridge_startup_hold_test')
    herd_towards(node, 'h1', 2)
    cmds = ros.collect(node, TwistStamped, '/h1/cmd_vel')
    launch(
        bridge_command(
            'h1',
            startup_hold=1.5,
        )
    )
    first_drive = cmds.wait_for(lambda m: m.twist.linear.x > 0.1, timeout=30)
    before = [m for m in cmds.received() if stamp_of(m) < stamp_of(first_drive)]
    # Its commands reach us from discovery on, as its first pose and phase flag reach it.
    assert stamp_of(first_drive) - stamp_of(before[0]) >= 1.5 - 0.1
    assert all(m.twist.linear.x == 0.0 for m in before)


def test_a_pose_in_another_frame_stops_the_robot(ros, bridge):
    node = ros.node('bridge_frame_test')
    state = {'frame': 'world'}

    def make_pose():
        msg = pose_msg(node, 1.0, 1.0, 0.0)
        msg.header.frame_id = state['frame']
        return msg

    herd_towards(node, 'h0', 9, make_pose)
    cmds = ros.collect(node, TwistStamped, '/h0/cmd_vel')
    cmds.wait_for(lambda m: m.twist.linear.x > 0.1, timeout=30)
    state['frame'] = 'map'
    n = len(cmds.messages)
    cmds.wait_for(lambda m: m.twist.linear.x == 0.0, timeout=5, since=n)
    bridge.wait_for_log("pose is in frame 'map', not 'world'")
