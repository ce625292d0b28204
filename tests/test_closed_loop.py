"""
The whole system, every node a process over DDS under simulated time.

The demo command herds a sheep into the goal on a small map, and no sheep escapes -- checked here
from the mission log with the caging core, independently of what the planner reports.
"""

import json
import os
import pathlib
import re
import signal
import subprocess
import time

from herding_bringup.mission_check import check_escapes
from herding_bringup.mission_log import read_mission_log
from herding_msgs.msg import Phase
from herding_planner.planning.maps import shipped_map
from herding_planner.planning.planning_log import read as read_planning_log
from herding_planner.planning.planning_log import same_decision
from herding_sheep_sim.sheep_behaviours import FlockSettings
import numpy as np
from ros_harness import demo_command, SMALL_MISSION
import shapely


def test_demo_herds_the_flock_into_the_goal_without_an_escape(tmp_path):
    out = tmp_path / 'mission'
    run = subprocess.run(
        [
            *demo_command(*SMALL_MISSION),
            '--time-limit',
            '240',
            '--output',
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=280,
    )
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert 'SUCCESS' in run.stdout
    summary = json.loads((out / 'summary.json').read_text())
    assert summary['success'] and summary['steps'] > 0
    log = read_mission_log(out / 'mission.jsonl')
    phases = [p['phase'] for p in log.phases]
    assert Phase.HERDING in phases and Phase.REPULSION in phases and phases[-1] == Phase.DONE
    check = check_escapes(log)
    assert check.caged_from is not None and check.records_checked > 100
    assert check.escapes == 0, f'escape at t = {check.first_escape} s'
    assert log.has_truth and check.judged_on == 'ground truth'
    # The planner's count of path steps unsafe in full for the measured sheep (its herding
    # action's result): each phase that says so (a step taken in part, a hold, a re-plan) was
    # one, and only a re-plan leaves one unsaid.
    said = sum('unsafe for the measured sheep' in p['reason'] for p in log.phases)
    assert said <= summary['unsafe_steps'] <= said + summary['replans']
    # The planner said DONE when the sheep was truly in the goal region. Its pose then (not
    # noisy here, up to 50 ms old) need not be in the log, which keeps fewer poses when the
    # machine is loaded: the sheep's true place at the log's last pose before the decision
    # is at most as far outside as a sheep moves (herded or repelled, the faster) in between.
    # Not the log's last pose: the log goes on after DONE, and the sheep may step out again.
    decided = next(p['stamp'] for p in log.phases if p['phase'] == Phase.DONE)
    last = np.searchsorted(log.times, decided, side='right') - 1
    outside = shapely.distance(
        shipped_map(log.meta['map']).goal, shapely.points(log.true_sheep[last])
    ).max()
    flock = FlockSettings()
    fastest = max(flock.herding_speed, flock.repulsion_speed)  # the demo's sheep [m/s]
    reach = fastest * (decided - log.times[last] + 0.05)
    assert outside <= reach, (outside, log.true_sheep[last])
    for name in ('trajectories.png', 'p_max.png'):
        assert (out / name).stat().st_size > 10_000
    # The planner logged its attempts (on the simulation's node budget): the first replays
    # offline, in this process, to the path the planner node found.
    attempts = read_planning_log(out / 'planning.jsonl')
    assert len(attempts) >= 1 and attempts[0].result['success'] and attempts[0].replays_exactly
    assert same_decision(attempts[0].result, attempts[0].run())


def test_mocap_faults_hold_the_mission_which_then_goes_on_without_an_escape(tmp_path):
    # While herding, the sheep is occluded for 3.5 s (reported at the origin), herder_2 is
    # reported 1 m off for 1 s (a jump: 100 poses in a row, a glitch however many agree; the
    # simulated sheep take it for real after 3 and flee the phantom: at 1.5 s one fled out),
    # later a herder's pose turns NaN for 3.5 s; throughout, 10 % of the poses are lost and
    # every pose is 20 ms late. The team holds through each and herds on with its cage. The
    # planner steers by a pose up to its pose_timeout of 1 s old, so it holds for the last
    # 2.5 s of an occlusion; in real time, and that long, because on a loaded 2-core machine
    # the planner node has gone more than a second without a tick.
    out = tmp_path / 'mission'
    run = subprocess.run(
        [
            *demo_command(*SMALL_MISSION),
            '--real-time-factor',
            '1',
            '--time-limit',
            '200',
            '--output',
            str(out),
            '--mocap-dropout',
            '0.1',
            '--mocap-latency',
            '0.02',
            '--mocap-fault',
            'herder_2:jump:25:26',
            '--mocap-fault',
            'sheep_0:origin:20:23.5',
            '--mocap-fault',
            'herder_1:nan:30:33.5',
        ],
        capture_output=True,
        text=True,
        timeout=280,
    )
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    planner = (out / 'logs' / 'planner.log').read_text()
    # A hold names every subject without a fresh pose at that instant (a dropped pose of
    # another may be among them).
    held = {
        name
        for names in re.findall(r'holding: no fresh pose of ([\w, ]+)', planner)
        for name in names.split(', ')
    }
    assert {'sheep_0', 'herder_1', 'herder_2'} <= held, held
    assert 'pose of herder_2 ignored: pose jumped' in planner
    assert 're-acquiring' not in planner and 'herder herder_2 failed' not in planner, planner[
        -3000:
    ]
    simulation = (out / 'logs' / 'simulation.log').read_text()  # the world, the sheep, the bridges
    assert 'herder_2: stopping: pose jumped' in simulation
    assert 'herder_1: stopping: pose has a NaN' in simulation
    log = read_mission_log(out / 'mission.jsonl')
    # The glitch is in the log's measured poses (the analysis sees it), not in the truth.
    during = (log.times >= 25.05) & (log.times < 25.45)
    assert during.any()
    measured, true = log.herders[during, 2], log.true_herders[during, 2]
    assert np.nanmin(measured[:, 0] - true[:, 0]) > 0.9
    check = check_escapes(log)
    assert check.judged_on == 'ground truth'
    assert check.records_checked > 100 and check.escapes == 0, (
        f'escape at t = {check.first_escape} s'
    )


def test_a_herder_that_dies_mid_mission_is_left_behind_and_the_rest_finish(tmp_path):
    # --fail-herder stops herder_2's bridge 15 s into the mission (a process of its own, as
    # on its robot): its wheels stop, its bridge falls silent, the planner fails it after
    # bridge_timeout and re-forms with the others.
    out = tmp_path / 'mission'
    run = subprocess.run(
        [
            *demo_command(),
            '--map',
            'lab_small',
            '--herders',
            '5',
            '--sheep',
            '1',
            '--time-limit',
            '300',
            '--output',
            str(out),
            '--fail-herder',
            'herder_2:15',
        ],
        capture_output=True,
        text=True,
        timeout=360,
    )
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    log = read_mission_log(out / 'mission.jsonl')
    assert [(f['subject'], f['what']) for f in log.faults] == [('herder_2', 'bridge stopped')]
    assert (
        'herder_2: stopping: the bridge is shutting down'
        in (out / 'logs' / 'bridge_herder_2.log').read_text()
    )
    planner = (out / 'logs' / 'planner.log').read_text()
    assert (
        'herder herder_2 failed: its bridge has been silent' in planner and 're-forming' in planner
    )
    # From a second after the fault on, herder_2 stands where it stopped.
    after = log.times >= log.faults[0]['t'] + 1.0
    track = log.true_herders[after, 2]
    assert after.sum() > 50 and np.ptp(track, axis=0).max() < 0.01
    check = check_escapes(log)
    assert check.escapes == 0, f'escape at t = {check.first_escape} s'
    assert log.result['success']


def _start_demo(out):
    """Start the small demo (its default time limit), its progress lines readable as they come."""
    return subprocess.Popen(
        [
            *demo_command(*SMALL_MISSION),
            '--output',
            str(out),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )


def test_ctrl_c_stops_the_demo_with_its_log_figures_and_summary(tmp_path):
    out = tmp_path / 'mission'
    run = _start_demo(out)
    lines = []
    try:
        for line in run.stdout:  # progress lines: "[t=  8.1 s] HERDING   step 9/36 ..."
            lines.append(line)
            # Any phase of a step: the progress lines come every few seconds and may
            # all fall in repulsion phases, or all in herding ones; the phase's name is
            # padded to a column.
            if re.match(r'\[t=[ \d.]+ s\] +\w+ +step \d+/', line):
                run.send_signal(signal.SIGINT)
                break
        output = ''.join(lines) + run.communicate(timeout=60)[0]
    finally:
        if run.poll() is None:
            run.kill()
    assert run.returncode == 128 + signal.SIGINT, output[-3000:]
    assert 'STOPPED: stopped by SIGINT' in output and 'Traceback' not in output, output[-3000:]
    summary = json.loads((out / 'summary.json').read_text())
    assert (
        summary['stopped_by_signal'] == signal.SIGINT
        and not summary['success']
        and summary['steps'] > 0
    )
    log = read_mission_log(out / 'mission.jsonl')
    assert check_escapes(log).escapes == 0
    assert (out / 'trajectories.png').stat().st_size > 10_000


def _children(pid: int) -> list[int]:
    found = []
    for stat in pathlib.Path('/proc').glob('[0-9]*/stat'):
        try:
            fields = stat.read_text().rsplit(')', 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            found.append(int(stat.parent.name))
    return found


def _running(pid: int) -> bool:
    """Alive and not a zombie (the orphans' new parent may be slow to reap them)."""
    try:
        return pathlib.Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()[0] != 'Z'
    except OSError:
        return False


def _niceness_and_name(pid: int) -> tuple[int, str]:
    stat = pathlib.Path(f'/proc/{pid}/stat').read_text()
    fields = stat.rsplit(')', 1)[1].split()  # fields[0] is stat's field 3: nice is field 19
    command = pathlib.Path(f'/proc/{pid}/cmdline').read_bytes().split(b'\0')
    return int(fields[16]), ' '.join(part.decode() for part in command[:2])


def test_the_demo_runs_the_simulation_at_a_lower_priority_than_the_planner(tmp_path):
    # The stand-ins for the robots and the mocap must not take the planner's CPU (its
    # planning attempts would last several times their CPU budget in simulated time).
    out = tmp_path / 'mission'
    run = _start_demo(out)
    try:
        for line in run.stdout:
            if line.startswith('[t='):
                break
        own = os.nice(0)
        nodes = {pid: _niceness_and_name(pid) for pid in _children(run.pid)}
        planner = [n for n, name in nodes.values() if name.endswith('/planner')]
        simulation = [pid for pid, (_, name) in nodes.items() if not name.endswith('/planner')]
        assert planner == [own], nodes
        # The world, the sheep and the 4 bridges, in one process.
        assert [name.rsplit('/', 1)[-1] for _, name in (nodes[pid] for pid in simulation)] == [
            'simulation_host'
        ]
        assert {nodes[pid][0] for pid in simulation} == {min(own + 19, 19)}, nodes
        # With autogroups a nice value counts only inside a session: the sessions' groups too.
        for pid in simulation:
            group = pathlib.Path(f'/proc/{pid}/autogroup')
            if group.exists():
                assert group.read_text().split()[-1] == '19', (nodes[pid], group.read_text())
    finally:
        run.send_signal(signal.SIGINT)
        try:
            run.communicate(timeout=60)
        finally:
            if run.poll() is None:
                run.kill()


def test_a_demo_killed_outright_leaves_no_node_running(tmp_path):
    # SIGKILL gives the demo no chance to stop its nodes: they must stop by themselves
    # (each is told when its parent dies), the bridges with their last zero to the wheels.
    out = tmp_path / 'mission'
    run = _start_demo(out)
    nodes = []
    try:
        for line in run.stdout:
            if line.startswith('[t='):  # the mission runs: every node is up
                break
        nodes = _children(run.pid)
        assert len(nodes) == 2, nodes  # the planner; the world, the sheep and 4 bridges
        run.kill()
        run.wait(10)
        deadline = time.monotonic() + 20
        while any(_running(pid) for pid in nodes) and time.monotonic() < deadline:
            time.sleep(0.2)
        left = [pid for pid in nodes if _running(pid)]
        assert not left, f'nodes still running after the demo was killed: {left}'
    finally:
        if run.poll() is None:
            run.kill()
        for pid in nodes:
            if _running(pid):
                os.kill(pid, signal.SIGKILL)
    assert (
        'herder_0: stopping: the bridge is shutting down'
        in (out / 'logs' / 'simulation.log').read_text()
    )
