"""
One mission in a single process, without ROS: for quick what-ifs on the mission logic.

    scripts/run_benchmark.sh offline_mission [--map lab_narrow_passage] [--herders 6]
        [--sheep 2] [--mode wander] [--seed 0] [--fail HERDER:TIME] [--time-limit 1500]
        [--max-nodes 20000] [--planning-log FILE] [--start-from LOG[:K]]
        [--param NAME:=VALUE ...] [--phase-log FILE]

The same modules the nodes run -- the phase scheduler, the RRT caging planner (in this
process, one attempt at a time), the simulated world and the sheep models -- stepped
together at 20 Hz of simulated time, with each herder driven straight to its waypoint by
the bridge's controller (waypoint_control.py: proportional, capped at v_r, its arrival
tolerance included), without its DDS round trip, mocap latency or clock.
``--fail k:t`` declares herder k failed at t seconds (it stops where it is);
``--start-from LOG:K`` begins where a logged planning attempt stood (a stalled mission's
state, to replay on with other code or settings); ``--param horizon_replans:=3`` sets a
planner node parameter as ``ros2 run ... -p`` would; ``--phase-log FILE`` writes one JSON
line per phase (see ``PhaseLog``: the measured cage beside the plan's, to see where a cage
wears). Prints the mission's events and a summary; much faster than the demo, but not a
replacement for it: nothing here goes over DDS, and timing is ideal. Each planning attempt
has a node budget (node_budget.py), so a seed gives the same mission on every run and
machine.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

from herding_bridge.waypoint_control import WaypointController
from herding_common.phase import Phase
from herding_planner.mission.phase_scheduler import MissionScheduler
from herding_planner.node.planner_params import PARAMETERS, PlannerParams
from herding_planner.planning.maps import map_from_spec
from herding_planner.planning.planning_log import PlanningAttempt, PlanningLogWriter
from herding_planner.planning.planning_log import read as read_planning_log
from herding_sheep_sim.scenario import default_names, default_start
from herding_sheep_sim.sheep_behaviours import Flock, FlockSettings
from herding_sheep_sim.world import Body, HERDER, SHEEP, World
from node_budget import add_budget_argument, DEFAULT_NODES, NO_TIME_LIMIT
import numpy as np
import yaml

DT = 0.05  # [s]


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.strip().split('\n\n')[0])
    parser.add_argument('--map', dest='map_spec', default='lab_narrow_passage')
    parser.add_argument('--herders', type=int, default=6)
    parser.add_argument('--sheep', type=int, default=2)
    parser.add_argument('--mode', default='wander')
    parser.add_argument('--ratio', type=float, default=1.0, help='t_R / t_H')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument(
        '--min-cage-margin', type=float, default=0.12, help="[m], as the planner node's"
    )
    parser.add_argument(
        '--fail', default='', metavar='HERDER:TIME', help='declare herder HERDER failed at TIME s'
    )
    parser.add_argument('--time-limit', type=float, default=1500.0, help='simulated seconds')
    parser.add_argument(
        '--planning-log',
        default='',
        metavar='FILE',
        help='append every planning attempt to FILE (replay it with replay_planning)',
    )
    parser.add_argument(
        '--start-from',
        default='',
        metavar='LOG[:K]',
        help='begin on the map and from the herders and sheep of planning attempt K (from 0; '
        "default the last) of the planning log LOG, e.g. a stalled mission's "
        '(--map, --herders and --sheep are then taken from it)',
    )
    parser.add_argument(
        '--phase-log',
        default='',
        metavar='FILE',
        help="write one JSON line per phase to FILE: the measured cage's margin beside the "
        "plan's, and how far the sheep are from the plan's prediction",
    )
    add_param_argument(parser)
    add_budget_argument(parser)
    return parser.parse_args()


def add_param_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--param NAME:=VALUE``, a planner node parameter for every mission."""
    parser.add_argument(
        '--param',
        dest='parameters',
        action='append',
        type=parameter_setting,
        default=[],
        metavar='NAME:=VALUE',
        help='a planner node parameter (planner_params.py), e.g. horizon_replans:=3',
    )


def parameter_setting(text: str) -> tuple[str, object]:
    """Parse ``NAME:=VALUE`` (VALUE in YAML, as ROS parses ``-p``) against the node's types."""
    name, sep, value_text = text.partition(':=')
    defaults = {param.name: param.default for param in PARAMETERS}
    if not sep or name not in defaults:
        raise argparse.ArgumentTypeError(
            f'{text!r}: expected NAME:=VALUE with NAME one of {", ".join(sorted(defaults))}'
        )
    value = yaml.safe_load(value_text)
    default = defaults[name]
    if isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if type(value) is not type(default):
        raise argparse.ArgumentTypeError(
            f'{name}: {value_text!r} is not of type {type(default).__name__} '
            f'(its default is {default!r})'
        )
    return name, value


def main() -> int:
    args = parse_args()
    try:
        options = vars(args)
        options['parameters'] = dict(options['parameters'])
        result = run_mission(**options)
    except ValueError as exc:  # a bad --start-from or --fail: the user's input, not a crash
        print(f'offline_mission: {exc}', file=sys.stderr)
        return 2
    print(f'\n{"SUCCESS" if result["success"] else "FAILED"}: {result["reason"]}')
    print(
        f'  simulated time {result["simulated"]:.1f} s, {result["steps"]} herding steps, '
        f'{result["replans"]} re-plans (and {result["horizon_replans"]} from the measured state), '
        f'smallest margin {result["min_margin"]:.3f} m, '
        f'instants with a sheep outside every cage: {result["uncaged"]}, wall time '
        f'{result["wall"]:.0f} s'
    )
    return 0 if result['success'] and result['uncaged'] == 0 else 1


def run_mission(
    map_spec='lab_narrow_passage',
    herders=6,
    sheep=2,
    mode='wander',
    ratio=1.0,
    seed=0,
    min_cage_margin=0.12,
    fail='',
    time_limit=1500.0,
    max_nodes=DEFAULT_NODES,
    planning_log='',
    start_from='',
    quiet=False,
    planner_seed=None,
    p_max_rate=0.0,
    parameters=None,
    phase_log='',
) -> dict:
    """
    One offline mission; its result as plain values (the offline campaign's row).

    Times in seconds, margins in metres; ``uncaged``: 20 Hz instants with a true sheep outside
    every cage.

    ``planner_seed`` (default ``seed``) seeds the planning attempts apart from the sheep:
    missions of one planner seed and start plan the same first path, whatever the sheep do
    later (the paper's "the same path, repeated"). ``p_max_rate`` > 0 [Hz] samples the
    paper's P_max of the true flock into ``p_max`` at times ``p_max_t``, and the team's
    width (``formation_width``) into ``team_width``. ``parameters`` sets planner node
    parameters by name (``{'horizon_replans': 3}``) over the defaults; ``phase_log`` names
    a file for ``PhaseLog``'s lines.
    """
    if start_from:
        herding_map, herders0, sheep0 = logged_start(start_from)
        herders, sheep = len(herders0), len(sheep0)
    else:
        herding_map = map_from_spec(map_spec)
        herders0, sheep0 = default_start(herding_map, herders, sheep)
    herder_names, sheep_names = default_names(herders, sheep)
    params = node_parameters(
        herder_names,
        sheep_names,
        ratio,
        seed if planner_seed is None else planner_seed,
        min_cage_margin,
        max_nodes,
        parameters,
    )
    config = params.mission_config()
    world = World(
        herding_map.workspace,
        [
            Body(n, HERDER, *p, max_speed=config.herder_speed)
            for n, p in zip(herder_names, herders0)
        ]
        + [Body(n, SHEEP, *p, max_speed=0.2) for n, p in zip(sheep_names, sheep0)],
    )
    flock = Flock(sheep_names, [mode], herding_map, FlockSettings(), seed=seed)
    scheduler = MissionScheduler(herding_map, herders, config)
    controller = WaypointController(
        max_speed=config.herder_speed
    )  # the bridge's, with its defaults
    fail_herder, fail_time = (
        (int(fail.split(':')[0]), float(fail.split(':')[1])) if fail else (-1, 0)
    )
    log = PlanningLogWriter(planning_log)
    phases = PhaseLog(phase_log)
    scheduler.start()
    t, shown, smallest, uncaged, tick = 0.0, 0, math.inf, 0, 0
    sample_every = max(1, round(1.0 / (p_max_rate * DT))) if p_max_rate > 0 else 0
    p_max, p_max_t, team_width = [], [], []
    started = time.perf_counter()
    while t < time_limit and not scheduler.state.finished:
        positions, flock_now = world.positions(herder_names), world.positions(sheep_names)
        report = scheduler.monitor(positions, flock_now)
        if sample_every and tick % sample_every == 0:
            p_max.append(round(float(report.p_max), 5))
            p_max_t.append(round(t, 2))
            team_width.append(round(formation_width(positions[scheduler.members(positions)]), 4))
        tick += 1
        if report.all_caged:
            smallest = min(smallest, report.min_margin)
        else:
            uncaged += 1
        if fail_herder >= 0 and t >= fail_time and fail_herder not in scheduler.failed:
            scheduler.declare_failed(fail_herder, t, '--fail', positions[fail_herder])
        reached = scheduler.state.path_index
        scheduler.update(t, positions, flock_now)
        phases.record(t, scheduler, report, positions, flock_now, reached)
        request = scheduler.take_plan_request()
        if request is not None:
            planner_config = params.planner_config(
                scheduler.state.plans_requested - 1,
                scheduler.plan_slack,
                params.planning_time_limit,
            )
            attempt = PlanningAttempt(scheduler.planning_map, planner_config, *request, time=t)
            log.started(attempt)
            result = attempt.run()
            log.returned(result)
            scheduler.accept_plan(result, t)
        s = scheduler.state
        if not quiet:
            for text in s.events[shown:]:
                print(text)
        shown = len(s.events)
        for i, name in enumerate(herder_names):
            v = np.zeros(2)
            if (
                s.phase in (Phase.HERDING, Phase.ACQUIRING)
                and s.targets is not None
                and i not in scheduler.failed
                and np.isfinite(s.targets[i]).all()
            ):
                v = controller.world_velocity(positions[i], s.targets[i])
            world.command(name, v[0], v[1], 0.0, 'world')
        for name, v in zip(sheep_names, flock.velocities(s.phase, flock_now, positions, t, DT)):
            world.command(name, v[0], v[1], 0.0, 'world')
        world.step(DT)
        t += DT
    phases.close()
    s = scheduler.state
    return {
        'success': bool(s.success),
        'reason': s.reason or f'time limit of {time_limit:g} s reached',
        'simulated': round(t, 2),
        'steps': s.steps,
        'replans': s.replans,
        'horizon_replans': s.horizon_replans,
        'min_margin': float(smallest),
        'uncaged': uncaged,
        'wall': time.perf_counter() - started,
        'unsafe_steps': s.unsafe_steps,
        'flock_start': np.mean(sheep0, axis=0).tolist(),  # true centres [m]
        'flock_end': world.positions(sheep_names).mean(axis=0).tolist(),
        **({'p_max': p_max, 'p_max_t': p_max_t, 'team_width': team_width} if sample_every else {}),
    }


class PhaseLog:
    """
    One JSON line per phase of an offline mission, in ``path`` ('' writes nothing).

    Each: ``t`` [s] when it began, ``phase``, ``reason``; ``measured_margin`` [m] of the
    true flock in the herders' cage as it began (null if a sheep was not caged); and of the
    plan (``steps`` long) the state ``reached`` as it began (the herders stand there, or
    part of the way to the next after partial moves), with ``planned_margin`` [m] there for
    the plan's predicted sheep and ``prediction_error`` [m], the largest distance of a true
    sheep from where the plan predicted it there; ``herders``, ``sheep`` and ``predicted``
    (the plan's sheep there), positions [m] to the millimetre.
    """

    def __init__(self, path: str):
        self._file = open(path, 'w') if path else None
        self._sequence = None

    def record(
        self,
        t: float,
        scheduler: MissionScheduler,
        report,
        herders: np.ndarray,
        sheep: np.ndarray,
        reached: int,
    ) -> None:
        s = scheduler.state
        if self._file is None or s.sequence == self._sequence:
            return
        self._sequence = s.sequence
        line = {
            't': round(t, 2),
            'phase': Phase(s.phase).name,
            'reason': s.reason,
            'measured_margin': round(float(report.min_margin), 4) if report.all_caged else None,
            'herders': np.round(herders, 3).tolist(),
            'sheep': np.round(sheep, 3).tolist(),
        }
        plan = scheduler.plan
        if plan is not None and plan.steps > 0:
            k = min(reached, plan.steps)
            line.update(
                reached=k,
                steps=plan.steps,
                planned_margin=round(float(plan.margins[k]), 4),
                prediction_error=round(
                    float(np.max(np.linalg.norm(sheep - plan.sheep[k], axis=1))), 4
                ),
                predicted=np.round(plan.sheep[k], 3).tolist(),
            )
        self._file.write(json.dumps(line) + '\n')

    def close(self) -> None:
        if self._file is not None:
            self._file.close()


def formation_width(points: np.ndarray) -> float:
    """
    Return the smallest width of the points' convex hull [m].

    A team deforming through a passage narrows. The width is the least extent over the
    directions normal to a pair of points, among which lie the hull's edges, where the least
    width is attained.
    """
    if len(points) < 2:
        return 0.0
    i, j = np.triu_indices(len(points), 1)
    along = points[j] - points[i]
    normals = (
        np.c_[-along[:, 1], along[:, 0]]
        / np.maximum(np.linalg.norm(along, axis=1), 1e-12)[:, None]
    )
    extents = points @ normals.T
    return float((extents.max(axis=0) - extents.min(axis=0)).min())


def node_parameters(
    herder_names,
    sheep_names,
    ratio: float,
    seed: int,
    min_cage_margin: float,
    max_nodes: int,
    parameters=None,
) -> PlannerParams:
    """
    Return the planner node's parameters at their defaults, as the simulation sets them.

    The planning attempts are the running system's, on a node budget with no wall-clock cap
    (``max_nodes`` 0: the node's own CPU time limit); ``parameters`` by name on top.
    """
    values = {param.name: param.default for param in PARAMETERS}
    values.update(
        herder_names=list(herder_names),
        sheep_names=list(sheep_names),
        repulsion_ratio=ratio,
        seed=seed,
        min_cage_margin=min_cage_margin,
        planning_node_budget=max_nodes,
    )
    if max_nodes > 0:
        values['planning_wall_limit'] = NO_TIME_LIMIT
    values.update(parameters or {})
    return PlannerParams.from_values(values)


def logged_start(spec: str):
    """(map, herders, sheep) of the planning attempt ``LOG[:K]`` (planning_log.py)."""
    path, colon, number = spec.rpartition(':')
    if not colon or not number.lstrip('-').isdigit():
        path, number = spec, '-1'
    attempts = read_planning_log(path)
    if not attempts:
        raise ValueError(f'{path}: no planning attempt in it')
    attempt = attempts[int(number)]
    if attempt.fixed is not None and attempt.fixed.any():
        raise ValueError(
            f'{spec}: the attempt had failed herders standing in the cage; start from another'
        )
    return attempt.herding_map, attempt.herders, attempt.sheep


if __name__ == '__main__':
    sys.exit(main())
