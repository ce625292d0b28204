"""
The algorithms import and run without rclpy (they are used off-robot and in tests).

Every module of herding_planner but the node, and herding_common's pure modules.
"""

import pathlib
import subprocess
import sys

PACKAGE = pathlib.Path(__file__).resolve().parents[1] / 'herding_planner'
ROS_SHELLS = {'node'}  # the subpackage that is the ROS shell


def ros_free_modules() -> list[str]:
    modules = []
    for path in sorted(PACKAGE.rglob('*.py')):
        parts = path.relative_to(PACKAGE.parent).with_suffix('').parts
        if parts[-1] == '__init__' or (len(parts) > 2 and parts[1] in ROS_SHELLS):
            continue
        modules.append('.'.join(parts))
    return modules + [
        'herding_common.phase',
        'herding_common.frames',
        'herding_common.pose_watchdog',
        'herding_common.phase_expiry',
        'herding_common.subject_poses',
    ]


def test_there_are_modules_in_each_subpackage():
    modules = ros_free_modules()
    for sub in ('caging', 'planning', 'mission'):
        assert any(m.startswith(f'herding_planner.{sub}.') for m in modules)


def test_caging_core_does_not_import_rclpy():
    code = (
        'import sys\n'
        + ''.join(f'import {m}\n' for m in ros_free_modules())
        + 'from herding_planner.caging.cage_verification import verify_cage\n'
        + 'assert verify_cage([[0, 0], [2, 0], [1, 2]], [[1, 0.7]]).all_caged\n'
        + "print(sorted(m for m in sys.modules if m.startswith('rcl')))\n"
    )
    result = subprocess.run(
        [sys.executable, '-c', code], capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == '[]'
