"""
The names of the herding system's topics, services, actions and bridge nodes.

Every name is relative, so it resolves in the node's namespace: the nodes of one herding
system run in one namespace, and in the root namespace (the default) the names are the lab
layout, e.g. ``/herding/phase``, ``/vicon/herder_0/herder_0``, ``/herder_0/cmd_vel``. A second
system on the same ROS domain runs all of its nodes under a namespace of its own
(``--ros-args -r __ns:=/team_b``, or ``<push-ros-namespace>`` in a launch file), and a
remapping (``-r herding/phase:=...``) moves one name. Only the ROS-wide topics stay absolute:
``/clock``, which every node on simulated time reads, and ``/diagnostics``, which the
standard monitoring tools read.

The bridges share the system's namespace, so each is told apart by its node name,
:func:`bridge_node_name`.
"""

from __future__ import annotations

PHASE = 'herding/phase'
WAYPOINTS = 'herding/waypoints'
CAGE_STATUS = 'herding/cage_status'
MARKERS = 'herding/markers'
OPERATOR_STOP = 'herding/operator_stop'
HERD_ACTION = 'herding/herd'
DECLARE_HERDER_FAILED = 'herding/declare_herder_failed'
SIMULATION_STATE = 'simulation/state'

DIAGNOSTICS = '/diagnostics'
CLOCK = '/clock'

# The motion-capture driver's layout (e.g. vicon_bridge): one topic per subject.
MOCAP_POSE = 'vicon/{name}/{name}'


def check_pose_topic(pattern: str) -> None:
    """Raise ValueError unless ``pattern`` gives each subject a topic of its own."""
    if '{name}' not in pattern:
        raise ValueError(
            f'pose_topic must contain {{name}} (one topic per subject), got {pattern!r}'
        )
    try:
        pattern.format(name='subject')
    except (KeyError, IndexError, ValueError) as e:
        raise ValueError(f'pose_topic {pattern!r}: only {{name}} may be replaced ({e})') from None


def mocap_pose(subject: str, pattern: str = MOCAP_POSE) -> str:
    """Return the pose topic of one motion-capture ``subject`` (a herder or a sheep)."""
    return pattern.format(name=subject)


def cmd_vel(robot: str) -> str:
    """Return the body-frame velocity command of ``robot`` (herder or simulated sheep)."""
    return f'{robot}/cmd_vel'


def wheel_speeds(robot: str) -> str:
    return f'{robot}/wheel_speeds'


def led(robot: str) -> str:
    return f'{robot}/led'


def bridge_status(robot: str) -> str:
    return f'{robot}/bridge_status'


def bridge_node_name(herder: str) -> str:
    """Return the node name of the mocap bridge that drives ``herder``."""
    return f'mocap_bridge_{herder}'
