"""The bridge installs and runs on a herder alone: only rclpy, the message packages and numpy."""

import pathlib
import subprocess
import xml.etree.ElementTree as ET

from geometry_msgs.msg import PoseStamped, TwistStamped
from herding_common.qos import PLAN_QOS
from herding_msgs.msg import Phase, TeamWaypoints
from node_io import phase_msg, pose_msg, Streamer, waypoints_msg
import pytest
from rclpy.qos import qos_profile_sensor_data
from ros_harness import node_executable, python_node

ROOT = pathlib.Path(__file__).resolve().parents[1]
HERDER_RUNTIME = {
    'rclpy',
    'rcl_interfaces',
    'diagnostic_msgs',
    'std_msgs',
    'geometry_msgs',
    'herding_msgs',
    'herding_common',
    'python3-numpy',
}
MESSAGE_PACKAGES = {
    'std_msgs',
    'geometry_msgs',
    'builtin_interfaces',
    'action_msgs',
    'unique_identifier_msgs',
}


def dependencies(package: str, *kinds: str) -> set[str]:
    root = ET.parse(ROOT / 'src' / package / 'package.xml').getroot()
    return {e.text.strip() for kind in kinds for e in root.iter(kind)}


def test_the_bridge_package_depends_on_nothing_a_herder_lacks():
    assert (
        dependencies('herding_bridge', 'depend', 'exec_depend', 'build_depend') <= HERDER_RUNTIME
    )
    # herding_msgs, which comes along, needs only message packages at run time.
    assert dependencies('herding_msgs', 'depend', 'exec_depend') <= MESSAGE_PACKAGES | {
        'rosidl_default_runtime'
    }
    # and so does the shared runtime.
    assert (
        dependencies('herding_common', 'depend', 'exec_depend', 'build_depend') <= HERDER_RUNTIME
    )


def test_building_up_to_the_bridge_builds_only_the_messages_the_shared_runtime_and_the_bridge():
    listed = subprocess.run(
        [
            'colcon',
            'list',
            '--base-paths',
            str(ROOT / 'src'),
            '--names-only',
            '--packages-up-to',
            'herding_bridge',
        ],
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
    ).stdout.split()
    assert sorted(listed) == ['herding_bridge', 'herding_common', 'herding_msgs']


@pytest.fixture
def bridge_without_workstation_libraries(launch):
    executable = node_executable('herding_bridge', 'mocap_bridge')
    return launch(
        python_node(
            ROOT / 'tests' / 'nodes' / 'without_heavy_libraries.py',
            executable,
            '--ros-args',
            '-r',
            '__node:=mocap_bridge_h0',
            '-p',
            'robot_names:=[h0]',
        ),
        name='mocap_bridge_alone',
    )


def test_the_bridge_drives_a_herder_without_gudhi_shapely_or_scipy(
    ros, bridge_without_workstation_libraries
):
    node = ros.node('bridge_alone_test')
    Streamer(
        node,
        PoseStamped,
        '/vicon/h0/h0',
        100.0,
        lambda: pose_msg(node, 1.0, 1.0),
        qos_profile_sensor_data,
    )
    Streamer(
        node, Phase, '/herding/phase', 10.0, lambda: phase_msg(node, Phase.HERDING, 3), PLAN_QOS
    )
    Streamer(
        node,
        TeamWaypoints,
        '/herding/waypoints',
        2.0,
        lambda: waypoints_msg(node, 3, {'h0': (2.0, 1.0)}),
        PLAN_QOS,
    )
    cmds = ros.collect(node, TwistStamped, '/h0/cmd_vel')
    cmd = cmds.wait_for(lambda m: m.twist.linear.x > 0.1, timeout=30)
    assert cmd.twist.linear.x == pytest.approx(0.2)
    assert bridge_without_workstation_libraries.running
