"""The workspace as a ROS 2 user meets it: package metadata, the build, the bootstrap."""

import configparser
import os
import pathlib
import shutil
import subprocess
import sys

from ament_index_python.packages import get_package_prefix, get_package_share_directory
from catkin_pkg.package import parse_package
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
PYTHON_PACKAGES = ['herding_planner', 'herding_sheep_sim', 'herding_bridge']
ALL_PACKAGES = ['herding_msgs', *PYTHON_PACKAGES]


@pytest.mark.parametrize('name', ALL_PACKAGES)
def test_package_manifest_is_format_3_and_installed(name):
    package = parse_package(str(ROOT / 'src' / name / 'package.xml'))
    package.validate()
    assert package.package_format == 3
    assert package.name == name
    installed = pathlib.Path(get_package_share_directory(name)) / 'package.xml'
    assert installed.read_text() == (ROOT / 'src' / name / 'package.xml').read_text()


@pytest.mark.parametrize('name', PYTHON_PACKAGES)
def test_python_package_installs_nodes_where_ros2_run_looks(name):
    source = ROOT / 'src' / name
    assert parse_package(str(source / 'package.xml')).get_build_type() == 'ament_python'
    assert (source / 'resource' / name).is_file()
    cfg = configparser.ConfigParser()
    cfg.read(source / 'setup.cfg')
    assert cfg['develop']['script_dir'] == f'$base/lib/{name}'
    assert cfg['install']['install_scripts'] == f'$base/lib/{name}'
    marker = pathlib.Path(
        get_package_prefix(name), 'share', 'ament_index', 'resource_index', 'packages', name
    )
    assert marker.is_file()


def test_interface_package_is_importable_in_a_fresh_interpreter():
    # What a user does after sourcing install/setup.bash.
    result = subprocess.run(
        [
            sys.executable,
            '-c',
            'import herding_msgs.msg, herding_msgs.srv, herding_msgs.action; '
            'print(herding_msgs.msg.Phase.HERDING, herding_msgs.action.Herd.Goal().goal_region)',
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.split()[0] == '2'


def test_wheel_cmake_exports_point_at_this_interpreter():
    venv = pathlib.Path(sys.prefix)
    leftovers = [
        f for f in (venv / 'share').glob('*/cmake/*.cmake') if '/opt/python/cp3' in f.read_text()
    ]
    assert not leftovers, leftovers


def _bootstrap(root: pathlib.Path, **env):
    return subprocess.run(
        [str(root / 'scripts' / 'bootstrap.sh')],
        capture_output=True,
        text=True,
        timeout=600,
        env={**os.environ, **env},
    )


def test_second_bootstrap_reuses_venv_and_build():
    result = _bootstrap(ROOT)
    assert result.returncode == 0, result.stdout + result.stderr
    assert 'reusing the virtual environment' in result.stdout
    assert 'dependencies match requirements.txt' in result.stdout
    assert 'already point at this interpreter' in result.stdout
    assert 'colcon build in install/ is up to date' in result.stdout
    assert 'building the workspace' not in result.stdout


def test_bootstrap_failure_names_the_step_not_a_cmake_stack(tmp_path):
    # A copy of the workspace with a broken message definition, sharing this venv.
    work = tmp_path / 'ws'
    for part in ('scripts', 'tools', 'src'):
        shutil.copytree(ROOT / part, work / part, ignore=shutil.ignore_patterns('__pycache__'))
    for part in ('requirements.txt', 'colcon.meta'):
        shutil.copy(ROOT / part, work / part)
    with open(work / 'src' / 'herding_msgs' / 'msg' / 'Phase.msg', 'a') as broken:
        broken.write('\nnot_a_type field_with_no_such_type\n')

    result = _bootstrap(work, HERDING_VENV=sys.prefix)

    assert result.returncode != 0
    assert 'step "colcon-build" failed' in result.stderr
    assert str(work / 'log' / 'bootstrap' / 'colcon-build.log') in result.stderr
    assert len(result.stderr.splitlines()) <= 12, result.stderr  # a message, not CMake's stack
    assert 'not_a_type' in result.stderr  # and it shows the cause
