"""The sheep node over DDS: repulsion (eq. 6) with the herders still, escape while they move."""

import math
import time

from geometry_msgs.msg import TwistStamped
from herding_common.qos import PLAN_QOS
from herding_msgs.msg import Phase
from herding_planner.caging.cage_verification import verify_cage
from node_io import phase_msg, stream_poses, Streamer
import numpy as np
import pytest
from ros_harness import node_command

HERDING, REPULSION = 2, 3
HERDERS = {'h0': (3.0, 2.5), 'h1': (2.0, 3.2), 'h2': (1.0, 2.5), 'h3': (2.0, 1.6)}
SHEEP = (2.2, 2.3)


def _one_sheep(**params):
    """Return the sheep node's command line for the sheep s0 among HERDERS on lab_empty."""
    return node_command(
        'herding_sheep_sim',
        'sheep',
        map='lab_empty',
        sheep_names=['s0'],
        herder_names=list(HERDERS),
        **params,
    )


def test_sheep_flee_the_nearest_herder_when_still_and_head_for_the_weakest_point_when_herded(
    ros, launch
):
    launch(_one_sheep(modes=['escape']))
    node = ros.node('sheep_test')
    state = {'phase': REPULSION, 'step': 0, 'duration': 0.0}
    stream_poses(node, dict(HERDERS, s0=SHEEP))
    Streamer(
        node,
        Phase,
        '/herding/phase',
        10.0,
        lambda: phase_msg(node, state['phase'], state['step'], state['duration']),
        PLAN_QOS,
    )
    cmds = ros.collect(node, TwistStamped, '/s0/cmd_vel')

    herders = np.array(list(HERDERS.values()))
    y = np.array(SHEEP)
    d = np.hypot(*(herders - y).T)
    nearest = herders[np.argmin(d)]  # h3, below the sheep
    cmd = cmds.wait_for(lambda m: abs(m.twist.linear.x) + abs(m.twist.linear.y) > 0, timeout=30)
    v = np.array([cmd.twist.linear.x, cmd.twist.linear.y])
    assert cmd.header.frame_id == 'world'
    assert np.hypot(*v) == pytest.approx(0.2 / (1 + math.exp(-1 / d.min())), rel=1e-6)  # eq. (6)
    away = (y - nearest) / np.hypot(*(y - nearest))
    assert v / np.hypot(*v) == pytest.approx(away, abs=1e-6)

    state['phase'] = HERDING
    cage = verify_cage(herders, y[None])
    i, j = cage.sheep[0].weakest_segment
    target = (herders[i] + herders[j]) / 2
    n = len(cmds.messages)
    cmd = cmds.wait_for(
        lambda m: abs(np.hypot(m.twist.linear.x, m.twist.linear.y) - 0.08) < 1e-9,
        timeout=10,
        since=n,
    )
    v = np.array([cmd.twist.linear.x, cmd.twist.linear.y])
    assert v / 0.08 == pytest.approx((target - y) / np.hypot(*(target - y)), abs=1e-6)

    # A herding phase of 0.5 s that the planner fails to end (it goes on re-sending it):
    # once it has run out the sheep are repelled again, as the herders' LEDs show.
    state['phase'], state['step'], state['duration'] = HERDING, 9, 0.5
    n = len(cmds.messages)
    cmds.wait_for(
        lambda m: abs(np.hypot(m.twist.linear.x, m.twist.linear.y) - 0.08) < 1e-9,
        timeout=10,
        since=n,
    )
    cmd = cmds.wait_for(
        lambda m: np.hypot(m.twist.linear.x, m.twist.linear.y) > 0.1, timeout=5, since=n
    )
    v = np.array([cmd.twist.linear.x, cmd.twist.linear.y])
    assert v / np.hypot(*v) == pytest.approx(away, abs=1e-6)


def test_an_unknown_behaviour_is_refused_with_its_name(launch):
    process = launch(node_command('herding_sheep_sim', 'sheep', modes=['no_such_mode']))
    process.popen.wait(30)
    assert process.popen.returncode == 2
    assert "unknown sheep mode 'no_such_mode'" in process.log()


def test_a_restarted_sheep_node_rejoins_by_itself(ros, launch):
    # The phase flag is sent once, before the restart: transient-local, the new node gets it.
    argv = _one_sheep()
    node = ros.node('sheep_restart_test')
    stream_poses(node, dict(HERDERS, s0=SHEEP))
    node.create_publisher(Phase, '/herding/phase', PLAN_QOS).publish(phase_msg(node, REPULSION))
    cmds = ros.collect(node, TwistStamped, '/s0/cmd_vel')
    moving = lambda m: abs(m.twist.linear.x) + abs(m.twist.linear.y) > 0.1  # noqa: E731
    first = launch(argv, name='sheep_first')
    cmds.wait_for(moving, timeout=30)
    assert first.stop() == 0
    n = len(cmds.messages)
    launch(argv, name='sheep_restarted')
    cmds.wait_for(moving, timeout=30, since=n)


def test_a_herder_pose_that_jumps_stills_the_sheep_until_it_is_back(ros, launch):
    # A mocap glitch moves a herder's pose faster than a herder moves, for 1.5 s: the sheep
    # stand still rather than flee a herder that is not there (they would leave the real
    # cage), and flee the real one again once its pose is back. (A pose that stays where it
    # jumped is taken after herder_jump_confirm poses: test_subject_poses.py.)
    launch(_one_sheep())
    node = ros.node('sheep_jump_test')
    poses = dict(HERDERS, s0=SHEEP)
    stream_poses(node, poses)
    Streamer(node, Phase, '/herding/phase', 10.0, lambda: phase_msg(node, REPULSION), PLAN_QOS)
    cmds = ros.collect(node, TwistStamped, '/s0/cmd_vel')
    y = np.array(SHEEP)

    def away_from(place):
        u = (y - np.array(place)) / np.hypot(*(y - np.array(place)))

        def fits(m):
            v = np.array([m.twist.linear.x, m.twist.linear.y])
            return np.hypot(*v) > 0.1 and np.allclose(v / np.hypot(*v), u)

        return fits

    def still(m):
        return m.twist.linear.x == 0.0 and m.twist.linear.y == 0.0

    cmds.wait_for(away_from(HERDERS['h3']), timeout=30)
    n = len(cmds.messages)
    phantom = (2.2, 2.8)  # above the sheep, nearer it than any real herder
    poses['h3'] = phantom
    cmds.wait_for(still, timeout=10, since=n)
    time.sleep(1.5)
    poses['h3'] = HERDERS['h3']
    back = len(cmds.received())
    cmds.wait_for(away_from(HERDERS['h3']), timeout=10, since=back)
    glitch = cmds.messages[n:back]
    assert sum(map(still, glitch)) >= 20  # 20 Hz commands
    assert not any(map(away_from(phantom), glitch))
