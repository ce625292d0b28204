"""
A campaign mission's first planning attempt, offline.

Does the planner find a caging path from the start, and if not, how far did the flock get?

    scripts/run_benchmark.sh first_plan [--map lab_clutter] [--herders 6] [--sheep 3]
        [--max-nodes 20000] [--seeds 0 1 2]

The start is the campaign's and the demo's (scenario.default_start: a regular ring of
herders of 0.75 m radius about the sheep, which stand 0.3 m apart); the planner settings
are the planner node's defaults (margin floor 0.12 m, sheep spacing 0.3 m, the mission's
step slack), with a node budget per attempt (node_budget.py; ``--max-nodes 0`` for the
node's 10 s of CPU). One attempt per seed, in this process; prints per seed whether it
found a path, the CPU time it took, and (on a time-out) how far along the flock's guidance
path the most advanced cage of the search got. For questions such as "is it the time limit
or the team size" without running whole closed-loop missions.
"""

from __future__ import annotations

import argparse
import sys
import time

from herding_planner.mission.phase_scheduler import MissionConfig, MissionScheduler
from herding_planner.planning.maps import map_from_spec
from herding_planner.planning.rrt_caging_planner import CagingPlanner, PlannerConfig
from herding_sheep_sim.scenario import default_start
from node_budget import add_budget_argument, limits


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.strip().split('\n\n')[0])
    parser.add_argument('--map', default='lab_clutter')
    parser.add_argument('--herders', type=int, default=6)
    parser.add_argument('--sheep', type=int, default=3)
    parser.add_argument(
        '--time-limit', type=float, default=10.0, help='CPU seconds per attempt with --max-nodes 0'
    )
    add_budget_argument(parser)
    parser.add_argument('--seeds', type=int, nargs='+', default=[0, 1, 2])
    parser.add_argument(
        '--min-cage-margin', type=float, default=0.12, help="[m], as the planner node's"
    )
    return parser.parse_args()


def main() -> int:
    args = parse_args()
    herding_map = map_from_spec(args.map)
    herders, sheep = default_start(herding_map, args.herders, args.sheep)
    mission = MissionConfig()
    scheduler = MissionScheduler(herding_map, args.herders, mission)  # its planning map and slack
    budget = f'{args.max_nodes} nodes' if args.max_nodes else f'{args.time_limit:g} s of CPU'
    print(f'{args.map}: {args.herders} herders, {args.sheep} sheep, {budget} per attempt')
    found = 0
    for seed in args.seeds:
        planner = CagingPlanner(
            scheduler.planning_map,
            PlannerConfig(
                herder_speed=mission.herder_speed,
                sheep_speed=mission.sheep_speed,
                **limits(args.max_nodes, args.time_limit),
                time_clock='cpu',
                seed=seed,
                sheep_spacing=0.3,
                min_margin=args.min_cage_margin,
                step_slack=scheduler.plan_slack,
            ),
        )
        started = time.process_time()
        result = planner.plan(herders, sheep)
        cpu = time.process_time() - started
        found += result.success
        if result.success:
            outcome = f'path of {result.steps} steps, smallest margin {result.margins.min():.3f} m'
        elif result.path_length > 0:
            outcome = (
                f'no path: flock got {result.flock_progress:.2f} of {result.path_length:.2f} m'
            )
        else:
            outcome = f'no path: {result.reason}'
        print(f'  seed {seed}: {outcome}; {cpu:.1f} s CPU, {result.tree_size} nodes', flush=True)
    print(f'found a path in {found} of {len(args.seeds)} attempts')
    return 0


if __name__ == '__main__':
    sys.exit(main())
