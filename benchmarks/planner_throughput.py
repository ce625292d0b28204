#!/usr/bin/env python3
"""
Planner throughput.

Tree nodes per second and time to a path, this code beside an earlier commit's (default: the last
one before the compiled planning core), in one run.

    scripts/run_benchmark.sh planner_throughput [--max-nodes 20000] [--seeds 0 1 2]
        [--reference 2654d24] [--cells table2 lab]

With the optional ``ompl`` package (``.venv/bin/pip install ompl==2.0.1``) each cell also has
two rows of OMPL's RRT (C++) calling our checks, on the same starts and node budget, within
``--ompl-seconds``: with the state check only, and with our planner's edge rule (Proposition 2,
free team motion); see ompl_reference.py.

Cells: Table 2's narrow passages (gap/d 1.0 and 0.6, 4 and 7 herders, one sheep, the
statistics mode's random starts, v_s = v_r) and the lab maps from the campaign's start
(6 herders, 2 sheep, the planner node's settings). Each run plans with a node budget
(and no time limit that could bind first), so both codes grow the same kind of tree
on any machine; a run that finds a path stops early. Per cell: nodes per second over
all runs, the mean time of the runs that found a path, and how many did. The
reference runs in a temporary git worktree of that commit, in a child process.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
PACKAGES = ('herding_common', 'herding_planner', 'herding_sheep_sim', 'herding_bringup')
TABLE2_CELLS = [('1.0', '0.5', 4), ('1.0', '0.5', 7), ('0.6', '0.3', 4), ('0.6', '0.3', 7)]
LAB_CELLS = ['lab_small', 'lab_narrow_passage', 'lab_clutter']


def cells(which: list[str], envs: pathlib.Path) -> list[dict]:
    out = []
    if 'table2' in which:
        for row, param, n in TABLE2_CELLS:
            out.append(
                {
                    'label': f'Table 2 gap/d {row}, {n} herders',
                    'kind': 'table2',
                    'env': str(envs / f'narrow_passage_90deg_{param}.json'),
                    'herders': n,
                    'sheep': 1,
                }
            )
    if 'lab' in which:
        for name in LAB_CELLS:
            out.append(
                {
                    'label': f'{name}, 6 herders, 2 sheep',
                    'kind': 'lab',
                    'map': name,
                    'herders': 6,
                    'sheep': 2,
                }
            )
    return out


def problems(cell: dict, seeds: list[int]):
    """Yield (seed, map, planner settings, herders, sheep) of each run of the cell."""
    if cell['kind'] == 'table2':
        from herding_planner.planning.maps import load_benchmark_environment
        from herding_planner.planning.statistics_mode import random_start

        herding_map = load_benchmark_environment(cell['env'], goal=(-50.0, -20.0, -30.0, 0.0))
        config = {'herder_speed': 1.0, 'sheep_speed': 1.0, 'goal_test': 'sheep_and_herders'}
        for seed in seeds:
            herders, sheep = random_start(
                herding_map, cell['herders'], cell['sheep'], np.random.default_rng(seed)
            )
            yield seed, herding_map, config, herders, sheep
        return
    from herding_planner.mission.phase_scheduler import MissionConfig, MissionScheduler
    from herding_planner.planning.maps import map_from_spec
    from herding_sheep_sim.scenario import default_start

    base = map_from_spec(cell['map'])
    mission = MissionConfig()
    scheduler = MissionScheduler(base, cell['herders'], mission)
    herders, sheep = default_start(base, cell['herders'], cell['sheep'])
    config = {
        'herder_speed': mission.herder_speed,
        'sheep_speed': mission.sheep_speed,
        'sheep_spacing': 0.3,
        'min_margin': 0.12,
        'step_slack': scheduler.plan_slack,
    }
    for seed in seeds:
        yield seed, scheduler.planning_map, config, herders, sheep


def measure(cell: dict, seeds: list[int], max_nodes: int) -> dict:
    """Plan each seed from the cell's start with a node budget; the figures of the runs."""
    from herding_planner.planning.rrt_caging_planner import CagingPlanner, PlannerConfig

    runs = []
    for seed, herding_map, config, herders, sheep in problems(cell, seeds):
        planner = CagingPlanner(
            herding_map, PlannerConfig(**config, time_limit=1e9, max_nodes=max_nodes, seed=seed)
        )
        _ = planner.grid  # the map's clearance grid: preprocessing, outside the timing
        started = time.perf_counter()
        result = planner.plan(herders, sheep)
        runs.append(
            {
                'seconds': time.perf_counter() - started,
                'nodes': int(result.tree_size),
                'success': bool(result.success),
            }
        )
    return {'label': cell['label'], 'runs': runs}


def measure_ompl(
    cell: dict, seeds: list[int], max_nodes: int, seconds: float, edges: str
) -> dict:
    """Make the same runs with OMPL's RRT and our checks (ompl_reference.py)."""
    from herding_planner.planning.rrt_caging_planner import PlannerConfig
    import ompl_reference

    runs = [
        ompl_reference.plan(
            herding_map, PlannerConfig(**config), herders, sheep, max_nodes, seconds, edges
        )
        for _, herding_map, config, herders, sheep in problems(cell, seeds)
    ]
    return {'label': cell['label'], 'runs': runs}


def reference_results(commit: str, args) -> list[dict]:
    """Measure the same with the code of ``commit``, in a worktree and a child process."""
    with tempfile.TemporaryDirectory(prefix='herding-reference-') as folder:
        tree = pathlib.Path(folder) / 'tree'
        subprocess.run(
            ['git', '-C', str(ROOT), 'worktree', 'add', '--detach', str(tree), commit],
            check=True,
            capture_output=True,
        )
        try:
            env = dict(
                os.environ,
                PYTHONPATH=os.pathsep.join(
                    [str(tree / 'src' / p) for p in PACKAGES] + [os.environ.get('PYTHONPATH', '')]
                ),
            )
            command = [
                sys.executable,
                __file__,
                '--child',
                '--max-nodes',
                str(args.max_nodes),
                '--envs',
                str(args.envs),
                '--seeds',
                *map(str, args.seeds),
                '--cells',
                *args.cells,
            ]
            output = subprocess.run(
                command, env=env, check=True, capture_output=True, text=True
            ).stdout
        finally:
            subprocess.run(
                ['git', '-C', str(ROOT), 'worktree', 'remove', '--force', str(tree)],
                capture_output=True,
            )
    return json.loads(output.strip().splitlines()[-1])


def summary(result: dict) -> str:
    runs = result['runs']
    seconds = sum(r['seconds'] for r in runs)
    found = [r['seconds'] for r in runs if r['success']]
    time_to_path = f'{np.mean(found):6.2f} s' if found else '     -  '
    return (
        f'{sum(r["nodes"] for r in runs) / seconds:8.0f} nodes/s, path {len(found)}/{len(runs)} '
        f'in {time_to_path}'
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.strip().split('\n\n')[0])
    parser.add_argument(
        '--max-nodes', type=int, default=20_000, help='node budget per run (default 20000)'
    )
    parser.add_argument('--seeds', type=int, nargs='+', default=[0, 1, 2])
    parser.add_argument('--cells', nargs='+', default=['table2', 'lab'], choices=['table2', 'lab'])
    parser.add_argument('--envs', type=pathlib.Path, default=ROOT.parent / 'shared' / 'envs')
    parser.add_argument(
        '--reference',
        default='2654d24',
        help="commit to compare with ('' for none; default: before the compiled core)",
    )
    parser.add_argument(
        '--ompl-seconds',
        type=float,
        default=5.0,
        help='time cap of an OMPL reference run (0: no OMPL rows; they need the optional ompl '
        'package)',
    )
    parser.add_argument('--child', action='store_true', help=argparse.SUPPRESS)
    args = parser.parse_args()
    chosen = cells(args.cells, args.envs)
    if args.child:
        print(json.dumps([measure(cell, args.seeds, args.max_nodes) for cell in chosen]))
        return 0
    print(f'planner throughput: node budget {args.max_nodes} per run, seeds {args.seeds}')
    from herding_planner.jit import warm_up_kernels

    warm_up_kernels()  # loaded before the first timed plan, as the planner node does
    import ompl_reference

    ompl_rows = args.ompl_seconds > 0 and ompl_reference.available()
    if args.ompl_seconds > 0 and not ompl_rows:
        print("OMPL rows left out: the optional 'ompl' package is not installed")
    if args.reference:
        print(f'reference: commit {args.reference} (running first, in a worktree) ...', flush=True)
        reference = reference_results(args.reference, args)
    for k, cell in enumerate(chosen):
        ours = measure(cell, args.seeds, args.max_nodes)
        print(f'{cell["label"]:<34} this code: {summary(ours)}')
        if args.reference:
            print(f'{"":<34} {args.reference:>9}: {summary(reference[k])}')

            def rate(r):
                return sum(x['nodes'] for x in r['runs']) / sum(x['seconds'] for x in r['runs'])

            print(
                f'{"":<34} {"ratio":>9}: {rate(ours) / rate(reference[k]):.1f}x nodes per second',
                flush=True,
            )
        if ompl_rows:
            for edges, label in (('states', 'OMPL, states'), ('proposition2', 'OMPL, +Prop. 2')):
                ompl = measure_ompl(cell, args.seeds, args.max_nodes, args.ompl_seconds, edges)
                checks = sum(r['checks'] for r in ompl['runs'])
                seconds = sum(r['seconds'] for r in ompl['runs'])
                print(
                    f'{"":<20} {label:>23}: {summary(ompl)}; {checks / seconds:.0f} checks/s',
                    flush=True,
                )
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
