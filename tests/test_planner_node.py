"""
The planner node over DDS.

The phase sequence of a mission, its waypoints, the cage status, and herding requests it must
refuse.
"""

import json
import os
import signal
import time

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import Point32, PoseStamped
from herding_common.qos import PLAN_QOS
from herding_msgs.action import Herd
from herding_msgs.msg import BridgeStatus, CageStatus, Phase, TeamWaypoints
from herding_msgs.srv import DeclareHerderFailed
from node_io import pose_msg, stream_poses, Streamer
import numpy as np
import pytest
from rclpy.action import ActionClient
from rclpy.qos import qos_profile_sensor_data
from ros_harness import node_command
from rosgraph_msgs.msg import Clock

HERDERS = {'h0': (1.6, 1.5), 'h1': (1.0, 2.1), 'h2': (0.4, 1.5), 'h3': (1.0, 0.9)}


def planner_command(*, remaps=(), **parameters) -> list:
    """Return the planner's command line on lab_small for HERDERS and one sheep, s0."""
    defaults = {'map': 'lab_small', 'herder_names': list(HERDERS), 'sheep_names': ['s0']}
    return node_command('herding_planner', 'planner', remaps=remaps, **{**defaults, **parameters})


def _wait(ros, future, timeout=30):
    ros.wait_until(future.done, timeout, 'an action response')
    return future.result()


def test_phase_sequence_waypoints_and_refused_requests(ros, launch, tmp_path):
    record = tmp_path / 'mission.json'
    planner = launch(
        planner_command(
            autostart=False,
            repulsion_ratio=2.0,
            mission_record=record,
        )
    )
    node = ros.node('planner_test')
    positions = dict(HERDERS, s0=(1.0, 1.5))
    stream_poses(node, positions)
    phases = ros.collect(node, Phase, '/herding/phase', PLAN_QOS)
    waypoints = ros.collect(node, TeamWaypoints, '/herding/waypoints', PLAN_QOS)
    status = ros.collect(node, CageStatus, '/herding/cage_status')
    diagnostics = ros.collect(node, DiagnosticArray, '/diagnostics')
    client = ActionClient(node, Herd, '/herding/herd')
    assert client.wait_for_server(timeout_sec=30)

    # A goal outside the map is refused with the reason.
    bad = Herd.Goal()
    bad.goal_region.points = [Point32(x=5.0, y=0.0), Point32(x=6.0, y=0.0), Point32(x=6.0, y=1.0)]
    handle = _wait(ros, ros.send_goal(client, bad))
    result = _wait(ros, ros.in_executor(handle.get_result_async)).result
    assert not result.success and 'not inside the map' in result.reason

    goal = Herd.Goal()
    goal.goal_region.points = [
        Point32(x=2.7, y=0.9),
        Point32(x=3.8, y=0.9),
        Point32(x=3.8, y=2.1),
        Point32(x=2.7, y=2.1),
    ]
    handle = _wait(ros, ros.send_goal(client, goal))
    assert handle.accepted
    # A second request while the mission runs is refused.
    second = _wait(ros, ros.send_goal(client, goal))
    assert not second.accepted

    # The herders here never move (these poses are fixed), so the mission walks the first
    # steps of its plan from the same measured state: HOLDING (planning) -> HERDING ->
    # REPULSION (t_R = 2 t_H) -> HERDING ...
    phases.wait_for(lambda m: m.phase == Phase.HERDING, timeout=60)
    phases.wait_for(
        lambda m: (
            m.phase == Phase.HERDING
            and any(p.phase == Phase.REPULSION and p.step < m.step for p in phases.messages)
        ),
        timeout=30,
    )
    seen = []
    for m in phases.messages:
        if not seen or seen[-1].step != m.step:
            seen.append(m)
    kinds = [m.phase for m in seen]
    first_herding = kinds.index(Phase.HERDING)
    assert any(m.phase == Phase.HOLDING and 'planning' in m.reason for m in seen[:first_herding])
    herding = seen[first_herding]
    repulsion = next(m for m in seen[first_herding + 1:] if m.phase == Phase.REPULSION)
    assert repulsion.step == herding.step + 1
    assert repulsion.duration == pytest.approx(2.0 * herding.duration)
    wp = waypoints.wait_for(lambda w: w.step == herding.step)
    planned = len(diagnostics.received())  # reports from here on follow a planning attempt
    assert list(wp.herder_names) == list(HERDERS)
    assert wp.herding_duration == pytest.approx(herding.duration)
    assert wp.max_speed == pytest.approx(0.2)
    # The step is small: every herder moves less than the cage's margin allows.
    moves = [
        np.hypot(t.x - HERDERS[n][0], t.y - HERDERS[n][1])
        for n, t in zip(wp.herder_names, wp.targets)
    ]
    assert 0 < max(moves) < 0.2
    cage = status.wait_for(lambda s: s.all_caged)
    assert cage.sheep[0].sheep_name == 's0' and sorted(cage.sheep[0].chain) == sorted(HERDERS)
    assert cage.min_margin > 0 and cage.p_max > 0
    assert cage.header.frame_id == 'world'

    # /diagnostics: the mission with its planning attempts, the cage, the pose rates.
    def entries(report):
        return {
            s.name.split(': ')[-1]: {kv.key: kv.value for kv in s.values} for s in report.status
        }

    def caged_and_seen(
        report,
    ):  # a full second of poses (the first report's may be cut by discovery)
        e, levels = entries(report), {s.name.split(': ')[-1]: s.level for s in report.status}
        return (
            levels.get('cage') == DiagnosticStatus.OK
            and float(e['motion capture']['h0 [Hz]']) > 10
        )

    report = entries(  # poses streamed at 50 Hz
        diagnostics.wait_for(caged_and_seen, timeout=10, since=planned)
    )
    assert int(report['mission']['planning attempts']) >= 1
    assert float(report['cage']['min margin [m]']) > 0
    _wait(ros, ros.in_executor(handle.cancel_goal_async))
    result = _wait(ros, ros.in_executor(handle.get_result_async)).result
    assert not result.success and 'cancelled' in result.reason
    planner.wait_for_log('mission failed: cancelled by the client')
    ros.wait_until(lambda: not record.exists(), 5, "the ended mission's record deleted")


def test_planner_refuses_too_few_herders(launch):
    process = launch(node_command('herding_planner', 'planner', herder_names=['h0', 'h1']))
    process.popen.wait(30)
    assert process.popen.returncode == 2
    assert 'at least 3 herders' in process.log()


def test_a_planner_in_a_namespace_serves_it_and_may_read_a_shared_motion_capture(ros, launch):
    # A second team in the lab: its planner in /team_b, the motion capture's poses in the
    # root namespace, which an absolute pose_topic reaches.
    launch(
        planner_command(
            remaps=['__ns:=/team_b'],
            autostart=False,
            pose_topic='/vicon/{name}/{name}',
        )
    )
    node = ros.node('planner_namespace_test')
    stream_poses(node, dict(HERDERS, s0=(1.0, 1.5)))
    status = ros.collect(node, CageStatus, '/team_b/herding/cage_status')
    phases = ros.collect(node, Phase, '/team_b/herding/phase', PLAN_QOS)
    root_phases = ros.collect(node, Phase, '/herding/phase', PLAN_QOS)
    cage = status.wait_for(
        lambda m: m.all_caged, timeout=60
    )  # the first start may load the kernels
    assert sorted(cage.sheep[0].chain) == sorted(HERDERS)
    assert phases.wait_for(lambda m: m.phase == Phase.IDLE, timeout=5)
    client = ActionClient(node, Herd, '/team_b/herding/herd')
    assert client.wait_for_server(timeout_sec=10)
    assert not root_phases.received()


def test_planner_refuses_a_pose_topic_that_is_not_one_per_subject(launch):
    process = launch(node_command('herding_planner', 'planner', pose_topic='/vicon/{subject}'))
    process.popen.wait(30)
    assert process.popen.returncode == 2
    assert 'pose_topic' in process.log() and '{name}' in process.log()


def test_a_herder_declared_failed_leaves_the_team_and_a_silent_bridge_counts_as_failed(
    ros, launch
):
    herders = dict(HERDERS, h4=(1.45, 1.95))  # the square of HERDERS, and one more at a corner
    planner = launch(
        planner_command(
            herder_names=list(herders),
            bridge_timeout=1.0,
            horizon_replans=0,
        )
    )
    node = ros.node('planner_failure_test')
    positions = dict(herders, s0=(1.0, 1.5))
    stream_poses(node, positions)
    alive = dict.fromkeys(herders, True)
    for name in herders:
        Streamer(
            node,
            BridgeStatus,
            f'/{name}/bridge_status',
            5.0,
            lambda n=name: BridgeStatus(herder_name=n) if alive[n] else None,
        )
    phases = ros.collect(node, Phase, '/herding/phase', PLAN_QOS)
    phases.wait_for(lambda m: m.phase == Phase.HERDING, timeout=60)
    client = node.create_client(DeclareHerderFailed, '/herding/declare_herder_failed')
    assert client.wait_for_service(timeout_sec=30)

    unknown = _wait(
        ros, client.call_async(DeclareHerderFailed.Request(herder_name='h9', reason='test'))
    )
    assert not unknown.accepted and "unknown herder 'h9'" in unknown.message
    planner.wait_for_log('declare_herder_failed refused')

    n = len(phases.messages)
    answer = _wait(
        ros, client.call_async(DeclareHerderFailed.Request(herder_name='h1', reason='wheel broke'))
    )
    assert answer.accepted and '4 herders left' in answer.message
    planner.wait_for_log('herder h1 declared failed: wheel broke')
    phases.wait_for(
        lambda m: m.phase == Phase.HOLDING and 're-form' in m.reason, timeout=10, since=n
    )

    # A bridge that falls silent while the others go on: that herder has failed too.
    alive['h4'] = False
    planner.wait_for_log('herder h4 failed: its bridge has been silent', timeout=20)
    # Standing still, failed herders still fence the sheep; once h4 moves the cage no
    # longer counts on it.
    status = ros.collect(node, CageStatus, '/herding/cage_status')
    positions['h4'] = (1.8, 2.3)
    planner.wait_for_log('failed herder 4 no longer stands where it failed', timeout=10)
    cage = status.wait_for(lambda s: s.sheep and 'h4' not in s.sheep[0].chain, timeout=10)
    assert cage.all_caged and 'h1' in cage.sheep[0].chain


def test_a_restarted_planner_resumes_from_the_measured_state(ros, launch):
    argv = planner_command()
    node = ros.node('planner_restart_test')
    positions = dict(HERDERS, s0=(1.0, 1.5))
    stream_poses(node, positions)
    phases = ros.collect(node, Phase, '/herding/phase', PLAN_QOS)
    first = launch(argv, name='planner_first')
    phases.wait_for(lambda m: m.phase == Phase.HERDING, timeout=60)
    first.popen.kill()  # a crash: no goodbye
    first.popen.wait(10)
    n = len(phases.messages)
    second = launch(argv, name='planner_restarted')
    # It starts from what it measures: the flock is still caged, so it plans and herds on.
    phases.wait_for(lambda m: m.phase == Phase.HERDING, timeout=60, since=n)
    second.wait_for_log('already caged')


def test_a_restarted_planner_resumes_an_action_clients_mission_from_its_record(
    ros, launch, tmp_path
):
    record = tmp_path / 'mission.json'
    argv = planner_command(
        autostart=False,
        mission_record=record,
    )
    node = ros.node('planner_record_test')
    stream_poses(node, dict(HERDERS, s0=(1.0, 1.5)))
    phases = ros.collect(node, Phase, '/herding/phase', PLAN_QOS)
    first = launch(argv, name='planner_first')
    client = ActionClient(node, Herd, '/herding/herd')
    assert client.wait_for_server(timeout_sec=30)
    goal = Herd.Goal()  # not the map's goal: only the record knows it after the crash
    corners = [(2.7, 0.9), (3.8, 0.9), (3.8, 2.1), (2.7, 2.1)]
    goal.goal_region.points = [Point32(x=x, y=y) for x, y in corners]
    goal.planning_time_limit = 4.0
    assert _wait(ros, ros.send_goal(client, goal)).accepted
    phases.wait_for(lambda m: m.phase == Phase.HERDING, timeout=60)
    recorded = json.loads(record.read_text())
    assert (
        np.allclose(recorded['goal'], corners, atol=1e-6)
        and recorded['planning_time_limit'] == 4.0
    )
    first.popen.kill()  # a crash: the action goal dies with its server
    first.popen.wait(10)

    n = len(phases.messages)
    second = launch(argv, name='planner_restarted')
    second.wait_for_log('resuming the mission begun')
    phases.wait_for(lambda m: m.phase == Phase.HERDING, timeout=60, since=n)
    assert json.loads(record.read_text())['goal'] == recorded['goal']
    # Stopped by a signal, it keeps the record (a service manager's restart is a stop and a start).
    second.popen.send_signal(signal.SIGINT)
    assert second.popen.wait(10) == 0
    assert record.exists()


def test_a_stale_mission_record_is_not_resumed(ros, launch, tmp_path):
    record = tmp_path / 'mission.json'
    record.write_text(
        json.dumps(
            {
                'format': 'herding_mission/1',
                'map': 'lab_small',
                'begun': 0.0,
                'goal': [[2.7, 0.9], [3.8, 0.9], [3.8, 2.1]],
                'planning_time_limit': 4.0,
            }
        )
    )
    os.utime(record, (time.time() - 3600, time.time() - 3600))
    planner = launch(
        planner_command(
            autostart=False,
            mission_record=record,
        )
    )
    node = ros.node('planner_stale_record_test')
    stream_poses(node, dict(HERDERS, s0=(1.0, 1.5)))
    phases = ros.collect(node, Phase, '/herding/phase', PLAN_QOS)
    planner.wait_for_log('not resumed')
    assert '(more than 120 s)' in planner.log()
    phases.wait_for(timeout=10)
    time.sleep(3.0)  # every subject seen for a while: a resumed mission would have begun
    assert all(m.phase == Phase.IDLE for m in phases.received())


@pytest.mark.parametrize('stop_signal', [signal.SIGINT, signal.SIGTERM])
def test_a_planner_stopped_mid_mission_holds_the_herders_and_exits(ros, launch, stop_signal):
    planner = launch(
        planner_command(
            autostart=False,
        )
    )
    node = ros.node('planner_stop_test')
    stream_poses(node, dict(HERDERS, s0=(1.0, 1.5)))
    phases = ros.collect(node, Phase, '/herding/phase', PLAN_QOS)
    client = ActionClient(node, Herd, '/herding/herd')
    assert client.wait_for_server(timeout_sec=30)
    assert _wait(ros, ros.send_goal(client, Herd.Goal())).accepted  # the map's own goal
    phases.wait_for(lambda m: m.phase == Phase.HERDING, timeout=60)
    n = len(phases.messages)
    # The action's wait loop runs in the executor's thread pool while the signal comes.
    planner.popen.send_signal(stop_signal)
    assert planner.popen.wait(10) == 0
    last = phases.wait_for(lambda m: m.phase == Phase.HOLDING, timeout=5, since=n)
    assert 'the planner shut down' in last.reason
    planner.wait_for_log('mission failed: the planner shut down')
    # The action loop ended its goal and no callback ran into a destroyed entity.
    assert 'Goal state not set' not in planner.log()
    assert 'never retrieved' not in planner.log() and 'Destroyable' not in planner.log()


def test_a_herder_the_mocap_loses_for_long_leaves_the_team_and_may_rejoin_when_seen(ros, launch):
    herders = dict(HERDERS, h4=(1.45, 1.95))
    planner = launch(
        planner_command(
            herder_names=list(herders),
            herder_lost_timeout=2.0,
            autostart=False,
        )
    )
    node = ros.node('planner_lost_herder_test')
    seen = {'h4': False}
    stream_poses(node, dict(HERDERS, s0=(1.0, 1.5)))
    Streamer(
        node,
        PoseStamped,
        '/vicon/h4/h4',
        50.0,
        lambda: pose_msg(node, *herders['h4']) if seen['h4'] else None,
        qos_profile_sensor_data,
    )
    phases = ros.collect(node, Phase, '/herding/phase', PLAN_QOS)
    client = ActionClient(node, Herd, '/herding/herd')
    assert client.wait_for_server(timeout_sec=30)
    # A mission that starts before the planner has had h4's pose waits for it: that is no
    # lost herder (its time counts from the mission's start).
    assert _wait(ros, ros.send_goal(client, Herd.Goal())).accepted
    phases.wait_for(
        lambda m: m.phase == Phase.HOLDING and 'no fresh pose of h4' in m.reason, timeout=10
    )
    time.sleep(1.0)
    seen['h4'] = True
    phases.wait_for(lambda m: m.phase == Phase.HERDING, timeout=60)
    assert 'herder h4 failed' not in planner.log()
    n = len(phases.messages)
    seen['h4'] = False
    # A short loss only holds the mission; a long one takes h4 out of the team ...
    phases.wait_for(
        lambda m: m.phase == Phase.HOLDING and 'no fresh pose of h4' in m.reason,
        timeout=10,
        since=n,
    )
    planner.wait_for_log('herder h4 failed: no pose for', timeout=10)
    phases.wait_for(
        lambda m: m.phase == Phase.HOLDING and 're-form' in m.reason, timeout=10, since=n
    )
    # ... and the others go on herding without it.
    n = len(phases.messages)
    phases.wait_for(lambda m: m.phase == Phase.HERDING, timeout=60, since=n)
    seen['h4'] = True
    planner.wait_for_log('herder h4 is seen again', timeout=10)


def test_a_mission_begun_before_the_simulated_clock_runs_loses_no_herder_when_it_starts(
    ros, launch
):
    # Under use_sim_time the planner's clock reads 0 until the first /clock, which then
    # jumps to wherever the simulation is (seconds on). The mission's time, from which a
    # herder not yet seen counts as lost, begins with the clock, not at 0. (In the
    # multi-host test under load the first poses came just after that first /clock, and
    # three herders were "never seen in 7.0 s of mission".)
    planner = launch(
        planner_command(
            use_sim_time=True,
            herder_lost_timeout=2.0,
            autostart=False,
        )
    )
    node = ros.node('planner_sim_clock_test')
    sim = {'t': None, 'poses': False}

    def stamp():
        return Time(sec=int(sim['t']), nanosec=int(sim['t'] % 1 * 1e9))

    def clock():
        if sim['t'] is None:
            return None
        sim['t'] += 0.01
        return Clock(clock=stamp())

    Streamer(node, Clock, '/clock', 100.0, clock)
    for name, (x, y) in dict(HERDERS, s0=(1.0, 1.5)).items():
        Streamer(
            node,
            PoseStamped,
            f'/vicon/{name}/{name}',
            50.0,
            lambda x=x, y=y: pose_msg(node, x, y, 0.0, stamp()) if sim['poses'] else None,
            qos_profile_sensor_data,
        )
    phases = ros.collect(node, Phase, '/herding/phase', PLAN_QOS)
    client = ActionClient(node, Herd, '/herding/herd')
    assert client.wait_for_server(timeout_sec=30)
    assert _wait(ros, ros.send_goal(client, Herd.Goal())).accepted
    phases.wait_for(lambda m: m.phase == Phase.HOLDING, timeout=10)
    time.sleep(0.5)
    sim['t'] = 30.0  # the clock starts far beyond herder_lost_timeout ...
    time.sleep(1.0)
    sim['poses'] = True  # ... and the mocap's poses come a second later
    phases.wait_for(lambda m: m.phase == Phase.HERDING, timeout=60)
    assert 'failed' not in planner.log()
