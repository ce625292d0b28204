"""
The lab topology over real network links.

The planner, the simulated world (the robots and the mocap system) and the sheep node on a
"workstation", each herder's bridge on a "Raspberry Pi" of its own, the hosts network namespaces
joined by a virtual switch (netns.py). DDS discovers across the links
(ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET, inside the namespaces only; shared memory is off so that
nothing bypasses the cables).
"""

import json
import os
import re
import subprocess
import time

from herding_bringup.mission_check import check_escapes
from herding_bringup.mission_log import read_mission_log
import netns
import numpy as np
import pytest
from ros_harness import node_executable

WHY_NOT = netns.unavailable()
pytestmark = pytest.mark.skipif(bool(WHY_NOT), reason=f'no network namespaces here: {WHY_NOT}')


def lab_env(tmp_path) -> dict:
    return {
        'ROS_DOMAIN_ID': os.environ['ROS_DOMAIN_ID'],
        'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET',
        'FASTDDS_BUILTIN_TRANSPORTS': 'UDPv4',
        'ROS_LOG_DIR': str(tmp_path / 'ros-logs'),
    }


def start_bridges(lab, launch, env, herders: int) -> list:
    bridge = node_executable('herding_bridge', 'mocap_bridge')
    return [
        launch(
            lab.run(
                f'pi{k}',
                [
                    bridge,
                    '--ros-args',
                    '-r',
                    f'__node:=mocap_bridge_herder_{k}',
                    '-p',
                    'use_sim_time:=true',
                    '-p',
                    f'robot_names:=[herder_{k}]',
                ],
                env,
            ),
            name=f'bridge_pi{k}',
        )
        for k in range(herders)
    ]


def demo(lab, env, out, *args) -> subprocess.Popen:
    argv = [
        node_executable('herding_bringup', 'herding_demo'),
        '--map',
        'lab_small',
        '--bridges',
        'external',
        '--discovery',
        'subnet',
        '--output',
        out,
        *args,
    ]
    return subprocess.Popen(
        lab.run('ws', argv, env), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )


def planner_errors(out) -> str:
    """Return the planner's errors, for a failure message (its log is the demo's)."""
    log = out / 'logs' / 'planner.log'
    lines = log.read_text().splitlines() if log.exists() else ['(no planner log)']
    return '\nplanner errors:\n' + '\n'.join([line for line in lines if '[ERROR]' in line][-20:])


def check_mission(out, output: str):
    summary = json.loads((out / 'summary.json').read_text())
    assert summary['success'], output[-3000:] + planner_errors(out)
    check = check_escapes(read_mission_log(out / 'mission.jsonl'))
    assert check.records_checked > 100 and check.escapes == 0, (
        f'escape at t = {check.first_escape} s'
    )
    return summary


def test_bridges_on_their_own_hosts_herd_the_flock_home(tmp_path, launch):
    env = lab_env(tmp_path)
    out = tmp_path / 'mission'
    with netns.Lab(['ws', 'pi0', 'pi1', 'pi2', 'pi3']) as lab:
        bridges = start_bridges(lab, launch, env, 4)
        run = demo(
            lab, env, out, '--herders', '4', '--sheep', '1', '--time-limit', '240', '--quiet'
        )
        output, _ = run.communicate(timeout=400)
        assert run.returncode == 0, output[-3000:] + planner_errors(out)
        check_mission(out, output)
        assert all(bridge.running for bridge in bridges)
    # Every herder moved, and only its bridge, on its own host, could have driven it.
    log = read_mission_log(out / 'mission.jsonl')
    travelled = np.nansum(np.hypot(*np.diff(log.herders, axis=0).transpose(2, 0, 1)), axis=0)
    assert np.all(travelled > 0.3), travelled


def test_a_pi_cut_off_mid_mission_stops_and_the_others_re_form_the_cage(tmp_path, launch):
    env = lab_env(tmp_path)
    out = tmp_path / 'mission'
    with netns.Lab(['ws', 'pi0', 'pi1', 'pi2', 'pi3', 'pi4']) as lab:
        bridges = start_bridges(lab, launch, env, 5)
        run = demo(lab, env, out, '--herders', '5', '--sheep', '1', '--time-limit', '300')
        run_output = []
        cut_at = None
        deadline = time.monotonic() + 400
        # Progress lines ("[t=  8.1 s] HERDING ...") sample the phase once a second, and
        # herding phases end on arrival: a cut mid-mission is one in a path's steps.
        for line in run.stdout:
            run_output.append(line)
            if (
                cut_at is None
                and line.startswith('[t=')
                and re.search(r's\] (HERDING|REPULSION) ', line)
                and float(line[3: line.index('s]')]) >= 8.0
            ):
                lab.cut('pi2')
                cut_at = time.monotonic()
            assert time.monotonic() < deadline, ''.join(run_output)[-3000:]
        run.wait(30)
        output = ''.join(run_output)
        assert cut_at is not None, output[-3000:] + planner_errors(out)
        assert run.returncode == 0, output[-3000:] + planner_errors(out)
        check_mission(out, output)
    # The cut-off bridge stopped its wheels by its own watchdog...
    assert 'herder_2: stopping: no pose has arrived' in bridges[2].log()
    # ...the planner found the herder gone and re-formed the cage with the others...
    planner_log = (out / 'logs' / 'planner.log').read_text()
    assert 'herder herder_2 failed: its bridge has been silent' in planner_log
    assert 're-forming' in planner_log
    # ...and herder_2 stood still from shortly after the cut (its wheels at zero).
    log = read_mission_log(out / 'mission.jsonl')
    failed_at = float(re.search(r't=([0-9.]+) s: herder 2 failed', planner_log).group(1))
    after = log.herders[log.times > failed_at, 2]
    assert np.ptp(after[~np.isnan(after[:, 0])], axis=0).max() < 0.02
