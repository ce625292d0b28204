"""The simulated world node over DDS: integration, collisions, the pose stream, /clock, faults."""

from geometry_msgs.msg import PoseStamped, TwistStamped
from node_io import Streamer
import pytest
from rclpy.qos import qos_profile_sensor_data
from ros_harness import node_command
from rosgraph_msgs.msg import Clock


def _seconds(stamp):
    return stamp.sec + 1e-9 * stamp.nanosec


def test_world_moves_robots_publishes_vicon_poses_and_the_clock(ros, launch):
    launch(
        node_command(
            'herding_sheep_sim',
            'simulated_world',
            map='lab_empty',
            herder_names=['h0'],
            sheep_names=['s0'],
            herder_start='[1.0, 1.0]',
            sheep_start='[3.0, 4.7]',
            mocap_faults="['s0:origin:5.0:5.5']",
        )
    )  # late enough that discovery is done
    node = ros.node('world_test')
    clock = ros.collect(node, Clock, '/clock')
    herder = ros.collect(node, PoseStamped, '/vicon/h0/h0', qos_profile_sensor_data)
    sheep = ros.collect(node, PoseStamped, '/vicon/s0/s0', qos_profile_sensor_data)

    def command(vx, vy, frame):
        msg = TwistStamped()
        msg.header.frame_id = frame
        msg.twist.linear.x, msg.twist.linear.y = vx, vy
        return msg

    # The herder: 0.5 m/s body-forward (facing world +x), capped at its 0.3 m/s limit.
    Streamer(node, TwistStamped, '/h0/cmd_vel', 20.0, lambda: command(0.5, 0.0, 'h0/base_link'))
    # The sheep: 0.1 m/s world +y, into the wall at y = 5 (it starts 0.3 m from it).
    Streamer(node, TwistStamped, '/s0/cmd_vel', 20.0, lambda: command(0.0, 0.1, 'world'))
    first = herder.wait_for(timeout=30)
    assert first.header.frame_id == 'world'
    assert first.pose.orientation.w == pytest.approx(1.0)
    late = herder.wait_for(
        lambda m: _seconds(m.header.stamp) > _seconds(first.header.stamp) + 2.0, timeout=30
    )
    dt = _seconds(late.header.stamp) - _seconds(first.header.stamp)
    speed = (late.pose.position.x - first.pose.position.x) / dt
    assert speed == pytest.approx(0.3, abs=0.03)
    assert late.pose.position.y == pytest.approx(1.0, abs=1e-9)
    # 100 Hz of simulated time: consecutive stamps 10 ms apart.
    stamps = [_seconds(m.header.stamp) for m in herder.messages[-20:]]
    gaps = [b - a for a, b in zip(stamps, stamps[1:])]
    assert sorted(gaps)[len(gaps) // 2] == pytest.approx(0.01, abs=1e-6)
    # The clock runs with the poses.
    tick = clock.wait_for(lambda c: _seconds(c.clock) >= _seconds(late.header.stamp))
    assert _seconds(tick.clock) > 2.0
    # The sheep stops at the wall: centre no closer than its radius (0.12 m).
    sheep.wait_for(lambda m: _seconds(m.header.stamp) > 6.0, timeout=30)
    ys = [m.pose.position.y for m in sheep.messages if m.pose.position.y != 0.0]
    assert max(ys) == pytest.approx(5.0 - 0.12, abs=0.002)
    # The scheduled occlusion: reported at the origin with an identity orientation.
    occluded = [m for m in sheep.messages if 5.0 <= _seconds(m.header.stamp) < 5.5]
    assert occluded and all(
        m.pose.position.x == 0.0 and m.pose.position.y == 0.0 for m in occluded
    )
    assert all(m.pose.position.x != 0.0 for m in sheep.messages if _seconds(m.header.stamp) >= 5.5)


def test_world_refuses_a_start_inside_an_obstacle(launch):
    process = launch(
        node_command(
            'herding_sheep_sim',
            'simulated_world',
            map='lab_narrow_passage',
            herder_names=['h0'],
            sheep_names=['s0'],
            herder_start='[4.0, 0.5]',
            sheep_start='[1.0, 1.0]',
        )
    )
    process.popen.wait(30)
    assert process.popen.returncode == 2
    assert 'start inside an obstacle' in process.log()
