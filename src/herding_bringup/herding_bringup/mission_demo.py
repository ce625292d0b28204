"""
The closed-loop demo: the planner and the simulation over DDS, one mission, a summary.

Starts the simulation's nodes (simulation.py: the simulated world, the sheep node and one
mocap bridge per herder, named after its herder as on the robots, together in one process,
simulation_host.py; and the planner in its own), all on simulated time and the simulation at
a lower CPU priority, ``--sim-niceness``: it stands in for machines of its own, and
simulated time slows rather than the planner starving); records the mission from an
in-process recorder node (mission_recorder.py); asks the planner for the mission with the
herding action; prints progress; and ends with a summary. In the output folder:
``mission.jsonl`` (the log), ``planning.jsonl`` (every planning attempt, planning_log.py),
``trajectories.png`` (Figs. 10-13), ``p_max.png`` (Fig. 14), ``summary.json`` and the
processes' logs under ``logs/``.
DDS stays on this machine (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``) in a domain of
its own, unless ``--discovery subnet``; with ``--bridges external`` the bridges run
elsewhere (on the herders' Pis, or the multi-host test's namespaces) and the demo
waits for every one of them. ``--fail-herder herder_3:60`` stops that herder's bridge 60 s
(simulated) into the mission, as a robot that dies: its wheels stop, its bridge falls
silent, and the planner must notice and re-form the cage (paper Fig. 15).
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import json
import math
import os
import pathlib
import signal
import sys
import time

from herding_bringup.mission_check import check_escapes
from herding_bringup.mission_figures import p_max_figure, trajectory_figure
from herding_bringup.mission_log import finite_or_none, MissionLogWriter, read_mission_log
from herding_bringup.node_processes import describe, executable, free_domain_id, Processes
from herding_bringup.simulation import params_file, simulation_nodes, write_host_parameters
from herding_common import topics
from herding_common.node_runner import catch_stop_signals
from herding_common.phase import Phase, phase_name
from herding_planner.jit import kernels_compiled, warm_up_kernels
from herding_planner.planning.maps import map_from_spec
from herding_sheep_sim.mocap import MocapFault
from herding_sheep_sim.scenario import default_names
from herding_sheep_sim.sheep_behaviours import behaviour_class

GOAL_SETTLE = 1.0  # [s] of wall time between finding the planner and asking it
GOAL_ANSWER_TIMEOUT = 30.0  # [s] of wall time for its answer
START_TIMEOUT = 120.0  # [s] of wall time for every node to come up
PROGRESS_PERIOD = 2.0  # [s] of wall time between progress lines


def parse_args(argv=None):
    parser = argparse.ArgumentParser(
        prog='herding_demo', description=__doc__.strip().split('\n\n')[0]
    )
    parser.add_argument(
        '--map', default='lab_narrow_passage', help='shipped map name or YAML file'
    )
    parser.add_argument('--herders', type=int, default=6, help='number of herders (>= 3)')
    parser.add_argument('--sheep', type=int, default=2, help='number of sheep (>= 1)')
    parser.add_argument(
        '--modes',
        default='wander',
        help='sheep herding mode(s), comma separated: wander, escape, away_from_goal, '
        'module:Class',
    )
    parser.add_argument('--ratio', type=float, default=1.0, help='t_R / t_H')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument(
        '--planner-seed',
        type=int,
        default=None,
        help='seed of the planner alone (default --seed): runs of one planner seed plan the same '
        'first path, whatever the sheep do',
    )
    parser.add_argument(
        '--sheep-spacing',
        type=float,
        default=0.3,
        help="how far apart the sheep keep [m] (the planner's prediction uses the same)",
    )
    parser.add_argument(
        '--real-time-factor', type=float, default=2.0, help='simulated seconds per wall second'
    )
    parser.add_argument('--pose-rate', type=float, default=100.0, help='mocap rate [Hz]')
    parser.add_argument(
        '--time-limit',
        type=float,
        default=600.0,
        help='give up after this much simulated time [s]',
    )
    parser.add_argument(
        '--sim-niceness',
        type=int,
        default=19,
        help='CPU niceness of the world, the sheep and the local bridges (0..19), so that the '
        'planner gets the cores it would have on its own computer',
    )
    parser.add_argument(
        '--output',
        type=pathlib.Path,
        default=None,
        help='output folder (default output/demo-<map>-<time>)',
    )
    parser.add_argument('--quiet', action='store_true', help='no progress lines')
    parser.add_argument(
        '--mocap-noise', type=float, default=0.0, help='position noise of the mocap [m, std]'
    )
    parser.add_argument('--mocap-latency', type=float, default=0.0, help='delay of every pose [s]')
    parser.add_argument(
        '--mocap-dropout', type=float, default=0.0, help='probability that a pose is lost'
    )
    parser.add_argument(
        '--mocap-fault',
        action='append',
        default=[],
        metavar='SUBJECT:KIND:START:END',
        help='a scheduled mocap fault (kind origin, nan, stop or jump; simulated seconds); '
        'repeatable',
    )
    parser.add_argument(
        '--fail-herder',
        action='append',
        default=[],
        metavar='HERDER:T',
        help="stop this herder's bridge T s (simulated) into the mission; repeatable",
    )
    parser.add_argument(
        '--bridges',
        choices=('local', 'external'),
        default='local',
        help='start a bridge per herder here, or wait for bridges run elsewhere',
    )
    parser.add_argument(
        '--discovery',
        choices=('localhost', 'subnet'),
        default='localhost',
        help='ROS_AUTOMATIC_DISCOVERY_RANGE for the nodes (subnet for external bridges)',
    )
    args = parser.parse_args(argv)
    for problem in _problems(args):
        parser.error(problem)
    return args


def _problems(args):
    """Everything wrong with the options, found before any node starts."""
    if args.herders < 3 or args.sheep < 1:
        yield 'need at least 3 herders and 1 sheep'
        return
    if not args.sheep_spacing >= 0:
        yield '--sheep-spacing must be >= 0'
    if not (
        args.ratio > 0 and args.real_time_factor > 0 and args.pose_rate > 0 and args.time_limit > 0
    ):
        yield '--ratio, --real-time-factor, --pose-rate and --time-limit must be > 0'
    if not 0 <= args.sim_niceness <= 19:
        yield '--sim-niceness must be in 0..19'
    if not (args.mocap_noise >= 0 and args.mocap_latency >= 0 and 0 <= args.mocap_dropout < 1):
        yield '--mocap-noise and --mocap-latency must be >= 0, --mocap-dropout in [0, 1)'
    herder_names, sheep_names = default_names(args.herders, args.sheep)
    for spec in args.mocap_fault:
        try:
            fault = MocapFault.parse(spec)
        except ValueError as exc:
            yield f'--mocap-fault: {exc}'
            continue
        if fault.subject not in herder_names + sheep_names:
            yield (
                f'--mocap-fault {spec!r}: no subject {fault.subject!r} '
                f'(subjects: {herder_names + sheep_names})'
            )
    modes = args.modes.split(',')
    if len(modes) not in (1, args.sheep):
        yield f'--modes: give one mode or one per sheep ({args.sheep}), got {len(modes)}'
    for mode in modes:
        try:
            behaviour_class(mode)  # a plug-in's module must import here as in the sheep node
        except ValueError as exc:
            yield f'--modes: {exc}'
    args.failures = []
    for spec in args.fail_herder:
        name, _, at = spec.rpartition(':')
        try:
            at = float(at)
        except ValueError:
            at = math.nan
        if name not in herder_names or not at > 0:
            yield (
                f'--fail-herder {spec!r}: want HERDER:T with HERDER one of {herder_names} '
                'and T > 0'
            )
        args.failures.append((at, name))
    if args.failures and args.bridges != 'local':
        yield '--fail-herder stops a bridge this command started: it needs --bridges local'
    args.failures.sort()


def _set_up_dds(args, out: pathlib.Path):
    """Confine DDS as asked and take a domain of our own; the domain's lock (or None)."""
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = args.discovery.upper()
    os.environ.pop('ROS_LOCALHOST_ONLY', None)
    os.environ.pop('ROS_STATIC_PEERS', None)
    lock = None
    if not os.environ.get('ROS_DOMAIN_ID'):
        domain, lock = free_domain_id()
        os.environ['ROS_DOMAIN_ID'] = str(domain)
    os.environ.setdefault('ROS_LOG_DIR', str(out / 'logs' / 'ros'))
    return lock


def _compile_kernels(quiet: bool) -> None:
    """
    Compile (or load) the planner's numba kernels.

    Compiled here the first time on a machine (a minute or two) rather than inside the
    planner node while the mission waits for it.
    """
    if kernels_compiled():
        return
    if not quiet:
        print(
            "compiling the planner's kernels (once per machine; a minute or two) ...", flush=True
        )
    seconds = warm_up_kernels()
    if not quiet:
        print(f'compiled in {seconds:.0f} s', flush=True)


def run(args) -> dict:
    # Ctrl-C (or SIGTERM) ends the mission like the time limit does: the nodes stop, and
    # the log, the figures and the summary of what was done are still written.
    stop_requested = catch_stop_signals()
    herding_map = map_from_spec(args.map)
    herder_names, sheep_names = default_names(args.herders, args.sheep)
    stamp = datetime.datetime.now().strftime('%Y%m%d-%H%M%S')
    out = args.output or pathlib.Path('output') / f'demo-{herding_map.name}-{stamp}'
    (out / 'logs').mkdir(parents=True, exist_ok=True)
    lock = _set_up_dds(args, out)
    _compile_kernels(args.quiet)
    procs = Processes(out / 'logs')
    # The planner logs its attempts beside the mission (replay_planning replays them).
    planning_log = str((out / 'planning.jsonl').resolve())
    nodes = [
        dataclasses.replace(n, overrides=dict(n.overrides, planning_log=planning_log))
        if n.package == 'herding_planner'
        else n
        for n in simulation_nodes(args, local_bridges=args.bridges == 'local')
    ]
    # A bridge that is to fail runs alone, so that it dies as a robot's would (simulation_host.py).
    failing = {name for _, name in args.failures}
    alone = [n for n in nodes if not n.hosted or n.herder in failing]
    procs.start(
        'simulation',
        [
            executable('herding_bringup', 'simulation_host'),
            *write_host_parameters(
                [n for n in nodes if n not in alone], out / 'logs' / 'simulation_overrides.yaml'
            ),
        ],
        niceness=args.sim_niceness,
    )
    for node in alone:
        procs.start(
            node.name,
            [executable(node.package, node.executable), *node.ros_arguments(params_file())],
            niceness=args.sim_niceness if node.hosted else 0,
        )
    writer = MissionLogWriter(out / 'mission.jsonl')
    writer.write(
        {
            'type': 'meta',
            't': 0.0,
            'map': herding_map.name,
            'map_spec': args.map,
            'herders': herder_names,
            'sheep': sheep_names,
            'modes': args.modes.split(','),
            'ratio': args.ratio,
            'seed': args.seed,
            'goal': list(herding_map.goal.exterior.coords),
        }
    )
    started = time.monotonic()
    try:
        result = _mission(
            args, herder_names, sheep_names, writer, procs, herding_map, stop_requested
        )
    finally:
        writer.close()
        procs.stop()
        if lock is not None:
            lock.close()
    wall = time.monotonic() - started
    log = read_mission_log(out / 'mission.jsonl')
    check = check_escapes(log)
    trajectory_figure(log, herding_map, out / 'trajectories.png')
    p_max_figure(log, out / 'p_max.png')
    summary = dict(
        result,
        wall_time=round(wall, 1),
        escapes=check.escapes,
        escapes_judged_on=check.judged_on,
        escape_instants=check.escape_instants,
        escaped_sheep=list(check.escaped_sheep),
        checked_records=check.records_checked,
        logged_min_margin=finite_or_none(check.min_margin),
        logged_max_p=check.max_p,
        output=str(out),
        stopped_by_signal=stop_requested[0] if stop_requested else None,
    )
    (out / 'summary.json').write_text(json.dumps(summary, indent=2) + '\n')
    return summary


def _mission(args, herder_names, sheep_names, writer, procs, herding_map, stop_requested) -> dict:
    from geometry_msgs.msg import Point32
    from herding_bringup.mission_recorder import MissionRecorder
    from herding_msgs.action import Herd
    import rclpy
    from rclpy.action import ActionClient
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from rclpy.signals import SignalHandlerOptions

    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)  # the demo's own handlers stay
    node = rclpy.create_node(
        'mission_recorder', parameter_overrides=[Parameter('use_sim_time', value=True)]
    )
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    recorder = MissionRecorder(node, writer, herder_names, sheep_names)
    client = ActionClient(node, Herd, topics.HERD_ACTION)
    result: dict = {'success': False, 'reason': ''}

    def stopped_by() -> str:
        return f'stopped by {signal.Signals(stop_requested[0]).name}' if stop_requested else ''

    def spin_starting():
        executor.spin_once(timeout_sec=0.05)
        if stop_requested:
            raise RuntimeError(f'{stopped_by()} while starting')
        if procs.dead():
            raise RuntimeError(f'node(s) exited during start-up: {describe(procs.dead())}')

    try:
        deadline = time.monotonic() + START_TIMEOUT
        while not client.wait_for_server(timeout_sec=0.5):
            spin_starting()
            if time.monotonic() > deadline:
                raise RuntimeError(
                    f"the planner's herding action did not appear within {START_TIMEOUT:g} s"
                )
        while not recorder.every_subject_seen():  # the world runs
            spin_starting()
            if time.monotonic() > deadline:
                raise RuntimeError(f'no poses of {recorder.unseen()} within {START_TIMEOUT:g} s')
        missing = herder_names
        while missing:  # every herder's bridge is up
            spin_starting()
            missing = [n for n in herder_names if node.count_publishers(f'/{n}/cmd_vel') == 0]
            if time.monotonic() > deadline:
                raise RuntimeError(f'no mocap bridge for {missing} within {START_TIMEOUT:g} s')
        # The planner answers on a writer that must have discovered our reader first: on a
        # busy machine that can take longer than the middleware waits, and the answer is
        # lost (a campaign mission hung here for 18 min while the planner herded to the end).
        # So give discovery a moment, and do not wait for the answer forever.
        settle = time.monotonic() + GOAL_SETTLE
        while time.monotonic() < settle:
            spin_starting()
        goal = Herd.Goal()
        goal.goal_region.points = [
            Point32(x=float(x), y=float(y)) for x, y in herding_map.goal.exterior.coords[:-1]
        ]
        sent = client.send_goal_async(
            goal, feedback_callback=lambda fb: setattr(recorder, 'feedback', fb.feedback)
        )
        answer_by = time.monotonic() + GOAL_ANSWER_TIMEOUT
        while not sent.done():
            spin_starting()
            if time.monotonic() > answer_by:
                raise RuntimeError(
                    'the planner did not answer the herding request within '
                    f'{GOAL_ANSWER_TIMEOUT:g} s '
                    f'(a lost DDS response?); phase now {phase_name(recorder.phase)}: see its log'
                )
        handle = sent.result()
        if not handle.accepted:
            raise RuntimeError('the planner refused the herding request')
        got = handle.get_result_async()
        t_start, last_print = recorder.now(), 0.0
        failures = list(args.failures)
        while not got.done():
            executor.spin_once(timeout_sec=0.05)
            while failures and recorder.now() - t_start >= failures[0][0]:
                _, name = failures.pop(0)
                procs.retire(f'bridge_{name}')
                recorder.fault(name, 'bridge stopped')
                if not args.quiet:
                    print(
                        f'[t={recorder.now() - t_start:6.1f} s] {name}: bridge stopped '
                        '(--fail-herder)',
                        flush=True,
                    )
            if procs.dead():
                result['reason'] = f'node(s) died: {describe(procs.dead())}'
                break
            stop = (
                f'time limit of {args.time_limit} s of simulated time reached'
                if recorder.now() - t_start > args.time_limit
                else stopped_by()
            )
            if stop:
                result['reason'] = stop
                handle.cancel_goal_async()
                end = time.monotonic() + 10
                while not got.done() and time.monotonic() < end:
                    executor.spin_once(timeout_sec=0.05)
                break
            if not args.quiet and time.monotonic() - last_print > PROGRESS_PERIOD:
                last_print = time.monotonic()
                print(recorder.progress_line(recorder.now() - t_start), flush=True)
        if got.done():
            r = got.result().result
            result = {
                'success': bool(r.success),
                'reason': r.reason,
                'steps': int(r.steps),
                'replans': int(r.replans),
                'unsafe_steps': int(r.unsafe_steps),
                'min_margin': r.min_margin,
                'p_max': r.p_max,
                'simulated_time': round(r.elapsed, 2),
            }
            if stop_requested:
                result['reason'] = stopped_by()
            # The planner sends its last phase flag (DONE, or HOLDING with the reason) before
            # the action's result, but on another DDS writer: the result can come first.
            final = Phase.DONE if r.success else Phase.HOLDING
            end = time.monotonic() + 2.0
            while recorder.phase != final and time.monotonic() < end:
                executor.spin_once(timeout_sec=0.05)
        writer.write(dict({'type': 'result', 't': recorder.now()}, **result))
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return result


def main(argv=None) -> int:
    args = parse_args(argv)
    try:
        summary = run(args)
    except (RuntimeError, ValueError) as exc:
        print(f'herding_demo: {exc}', file=sys.stderr)
        return 1
    print()
    verdict = 'SUCCESS' if summary['success'] and summary['escapes'] == 0 else 'FAILED'
    print(
        f'{"STOPPED" if summary["stopped_by_signal"] else verdict}'
        f'{": " + summary["reason"] if summary.get("reason") else ""}'
    )
    rows = [
        ('simulated time', f'{summary.get("simulated_time", float("nan"))} s'),
        ('wall time', f'{summary["wall_time"]} s'),
        ('herding steps', summary.get('steps')),
        ('re-plans', summary.get('replans')),
        ('steps unsafe in full', summary.get('unsafe_steps')),
        ('smallest cage margin', f'{summary.get("min_margin", float("nan")):.3f} m'),
        ('largest P_max', f'{summary.get("p_max", float("nan")):.3f}'),
        (f'escapes ({summary["escapes_judged_on"]}, from the log)', summary['escapes']),
        ('output', summary['output']),
    ]
    for label, value in rows:
        print(f'  {label:<32} {value}')
    if summary['stopped_by_signal']:
        return 128 + summary['stopped_by_signal']  # as the shell reports a process stopped by it
    return 0 if verdict == 'SUCCESS' else 1


if __name__ == '__main__':
    sys.exit(main())
