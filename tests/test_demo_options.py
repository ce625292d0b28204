"""
What a new user tries with the demo command.

A sheep plug-in of their own, and options that name something that does not exist (refused before
any node starts).
"""

import json
import os
import subprocess
import textwrap

import pytest
from ros_harness import demo_command, SMALL_MISSION

PLUGIN = textwrap.dedent('''
    """A sheep behaviour outside the workspace: wander, and say so once."""
    import pathlib

    from herding_sheep_sim.sheep_behaviours import Wander


    class NoteTaker(Wander):
        def velocity(self, view):
            marker = pathlib.Path(__file__).with_name("used")
            if not marker.exists():
                marker.write_text("used")
            return super().velocity(view)


    class Broken(Wander):
        def __init__(self, *args):
            raise RuntimeError("this plug-in refuses to start")
''')


def demo(*args, env=None, timeout=30):
    return subprocess.run(
        demo_command(*args),
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )


@pytest.fixture
def plugin(tmp_path):
    folder = tmp_path / 'plugins'
    folder.mkdir()
    (folder / 'mysheep.py').write_text(PLUGIN)
    return folder, dict(
        os.environ, PYTHONPATH=f'{folder}{os.pathsep}{os.environ.get("PYTHONPATH", "")}'
    )


def test_a_plug_in_behaviour_from_outside_the_workspace_runs_a_mission(tmp_path, plugin):
    folder, env = plugin
    out = tmp_path / 'mission'
    run = demo(
        *SMALL_MISSION,
        '--modes',
        'mysheep:NoteTaker',
        '--time-limit',
        '240',
        '--output',
        str(out),
        env=env,
        timeout=280,
    )
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert json.loads((out / 'summary.json').read_text())['success']
    assert (folder / 'used').read_text() == 'used'  # the sheep node ran the plug-in


def test_a_node_that_dies_at_start_up_is_reported_with_its_own_error(tmp_path, plugin):
    _, env = plugin
    out = tmp_path / 'mission'
    run = demo(
        *SMALL_MISSION,
        '--modes',
        'mysheep:Broken',
        '--output',
        str(out),
        env=env,
        timeout=120,
    )
    assert run.returncode == 1
    # Before the mission starts this is an error on stderr, after it the summary's verdict.
    said = run.stderr + run.stdout
    assert 'simulation (exit' in said  # the process of the world, the sheep and the bridges
    assert 'this plug-in refuses to start' in said
    assert str(out / 'logs' / 'simulation.log') in said


@pytest.mark.parametrize(
    'option, value, says',
    [
        ('--mocap-fault', 'herder_9:jump:1:2', "no subject 'herder_9'"),
        ('--modes', 'nosuchmod:Cls', 'cannot load it'),
        ('--modes', 'mysheep:Nothing', 'cannot load it'),
        ('--fail-herder', 'herder_7:30', 'want HERDER:T'),
    ],
)
def test_an_option_naming_something_that_does_not_exist_is_refused_before_anything_starts(
    tmp_path, plugin, option, value, says
):
    _, env = plugin
    out = tmp_path / 'mission'
    run = demo(
        '--map', 'lab_small', '--herders', '6', option, value, '--output', str(out), env=env
    )
    assert run.returncode == 2, run.stdout + run.stderr
    assert says in run.stderr
    assert not out.exists()  # no node was started, nothing was written
