"""
Bad input to the planner node.

A clear error that names the problem, no crash, and the herders held still. Parameters the node
cannot work with stop it at start-up (exit code 2, the problem in its log); bad data while it runs
gets a logged error, a status a user sees (the phase flag's reason, the action's result) and a
HOLDING phase.
"""

from herding_common.qos import PLAN_QOS
from herding_msgs.action import Herd
from herding_msgs.msg import Phase
from node_io import stream_poses
import pytest
from rclpy.action import ActionClient
from ros_harness import node_executable

HERDERS = {'h0': (1.6, 1.5), 'h1': (1.0, 2.1), 'h2': (0.4, 1.5), 'h3': (1.0, 0.9)}
BOWTIE = (
    'name: bowtie\nbounds: [0, 0, 4, 3]\ngoal: [3, 1, 3.8, 2]\n'
    'obstacles:\n  - [[1, 1], [2, 2], [2, 1], [1, 2]]\n'
)
GOAL_IN_WALL = (
    'name: walled\nbounds: [0, 0, 4, 3]\ngoal: [3, 1, 3.5, 2]\n'
    'obstacles:\n  - [2.9, 0.9, 3.6, 2.1]\n'
)


def planner_argv(*params):
    args = [
        '-p',
        'map:=lab_small',
        '-p',
        f'herder_names:=[{",".join(HERDERS)}]',
        '-p',
        'sheep_names:=[s0]',
    ]
    for p in params:
        args += ['-p', p]
    return [node_executable('herding_planner', 'planner'), '--ros-args', *args]


@pytest.mark.parametrize(
    'params, problem',
    [
        (['herder_speed:=-0.2'], 'herder_speed is outside its range [0.001, 10.0]'),
        (['sheep_speed:=0.0'], 'sheep_speed must be a finite number > 0'),
        (['repulsion_ratio:=0.0'], 'repulsion_ratio is outside its range'),
        (['safety_margin:=50.0'], 'larger than the map'),
        (['sheep_names:=[h0]'], 'subject names must be unique'),
        (['herder_names:=[h0, h1]'], 'at least 3 herders'),
        (['map:=/nonexistent/map.yaml'], 'cannot read'),
        (['map:={bowtie}'], 'invalid polygon'),
        (['map:={walled}'], 'goal is covered by obstacles'),
        (['map:={broken}'], 'not valid YAML'),
        (['goal_region:=[7.0, 7.0, 8.0, 8.0]'], "goal is not inside the map's bounds"),
        (
            ['acquisition_mode:=biggest'],
            'acquisition_mode must be one of smallest_cage, fewest_herders',
        ),
        (['recovery_margin:=-0.1'], 'recovery_margin is outside its range'),
        (['widening_reserve:=-0.01'], 'widening_reserve is outside its range'),
        (['herder_lost_timeout:=-1.0'], 'herder_lost_timeout is outside its range'),
        (['mission_record_max_age:=0.0'], 'mission_record_max_age is outside its range'),
        (["frame_id:=''"], 'frame_id is empty'),
        (
            ['planning_time_limit:=30.0', 'planning_wall_limit:=20.0'],
            'must be at least planning_time_limit',
        ),
    ],
)
def test_parameters_it_cannot_work_with_stop_it_with_the_reason(launch, tmp_path, params, problem):
    (tmp_path / 'bowtie.yaml').write_text(BOWTIE)
    (tmp_path / 'walled.yaml').write_text(GOAL_IN_WALL)
    (tmp_path / 'broken.yaml').write_text('name: broken\nbounds: [0, 0, 4\n')
    params = [
        p.format(
            bowtie=tmp_path / 'bowtie.yaml',
            walled=tmp_path / 'walled.yaml',
            broken=tmp_path / 'broken.yaml',
        )
        for p in params
    ]
    process = launch(planner_argv(*params))
    process.popen.wait(30)
    assert process.popen.returncode == 2, process.log()
    assert problem in process.log()


def test_poses_outside_the_map_or_not_finite_hold_the_herders_with_the_reason(ros, launch):
    planner = launch(planner_argv())
    node = ros.node('bad_pose_test')
    positions = dict(HERDERS, s0=(1.0, 1.5))
    stream_poses(node, positions)
    phases = ros.collect(node, Phase, '/herding/phase', PLAN_QOS)
    phases.wait_for(lambda m: m.step > 0 and 'planning' in m.reason or m.phase == 2, timeout=60)
    positions['s0'] = (12.0, 1.5)  # a subject mistaken for another, or a wrong frame
    planner.wait_for_log('pose of s0 at (12.00, 1.50) m is outside the map')
    phases.wait_for(
        lambda m: m.phase == Phase.HOLDING and 'no fresh pose of s0' in m.reason, timeout=10
    )
    positions['s0'] = (float('nan'), 1.5)
    planner.wait_for_log('pose of s0 ignored: pose has a NaN or infinite value')
    assert planner.running


def test_poses_in_another_frame_are_refused_with_the_reason(ros, launch):
    planner = launch(planner_argv())
    node = ros.node('frame_test')
    positions = dict(HERDERS, s0=(1.0, 1.5))
    streams = stream_poses(node, positions)
    phases = ros.collect(node, Phase, '/herding/phase', PLAN_QOS)
    phases.wait_for(
        lambda m: m.step > 0 and 'planning' in m.reason or m.phase == Phase.HERDING, timeout=60
    )
    sheep_stream = streams[list(positions).index('s0')]
    make = sheep_stream.make

    def in_map_frame():
        msg = make()
        msg.header.frame_id = 'map'
        return msg

    sheep_stream.make = in_map_frame
    planner.wait_for_log("pose of s0 ignored: it is in frame 'map', not 'world'")
    phases.wait_for(
        lambda m: m.phase == Phase.HOLDING and 'no fresh pose of s0' in m.reason, timeout=10
    )
    assert planner.running


def test_an_unreachable_goal_ends_the_mission_at_once_and_says_why(ros, launch, tmp_path):
    # A wall across the whole field: the goal is free, but nothing leads there.
    walled = tmp_path / 'cut_off.yaml'
    walled.write_text(
        'name: cut_off\nbounds: [0, 0, 4, 3]\ngoal: [2.9, 0.9, 3.8, 2.1]\n'
        'obstacles:\n  - [2.4, 0.0, 2.6, 3.0]\n'
    )
    planner = launch(planner_argv(f'map:={walled}', 'autostart:=false'))
    node = ros.node('unreachable_test')
    positions = dict(HERDERS, s0=(1.0, 1.5))
    stream_poses(node, positions)
    client = ActionClient(node, Herd, '/herding/herd')
    assert client.wait_for_server(timeout_sec=30)
    sent = ros.send_goal(client, Herd.Goal())  # no region given: the map's goal
    ros.wait_until(sent.done, 30, 'the goal response')
    handle = sent.result()
    assert handle.accepted
    got = ros.in_executor(handle.get_result_async)
    ros.wait_until(got.done, 60, "the mission's end")
    result = got.result().result
    assert not result.success and 'goal unreachable' in result.reason
    assert result.replans == 1  # not tried again and again
    planner.wait_for_log('mission failed: goal unreachable')
    assert planner.running
