#!/usr/bin/env python3
"""
Reproduce the paper's Tables 2 and 3 (RRT caging planner): ours beside two baselines.

    scripts/run_benchmark.sh rrt_tables [--tables 2 3] [--sheep 1|2|3] [--full]
        [--starts S --runs R --baseline-starts B] [--max-nodes N] [--baseline-nodes N]
        [--output output/rrt_tables] [--resume] [--workers N | --scheduler ADDRESS] [--report]

The authors' statistics mode: random start formations of n = 4..7 herders (see
herding_planner/planning/statistics_mode.py) with one sheep (--sheep 2 or 3 for the
variant), goal test "every sheep and every herder inside the goal rectangle", v_s = v_r
(their 3 eps_r safety rule). Environments come from shared/envs.

* Table 2: narrow_passage_90deg_<p>, gaps 10, 9, 8, 7, 6 (rows 1.0 ... 0.6),
  goal [-50, -20, -30, 0].
* Table 3: random_polygons_really_planar with four goals: the file's two
  statistics-mode rectangles, G3 = [-10, 10, 10, 30] in the middle of the map, the
  most densely surrounded 20 x 20 square we found (obstacles cover 31 % of the 8-unit
  ring around it and 26 % of its inside), and G4 = [28, 28, 48, 48], an open corner.

Per cell: ``--starts`` start formations x ``--runs`` seeds of our guided planner and, on
the first ``--baseline-starts`` of the same starts, one run of each baseline:
(a) Algorithm 4 exactly as published, every edge checked with Proposition 2
(``variant="paper"``); (b) the authors' code's rule (planning/authors_code_baseline.py:
states with a hole of persistence >= 0.25, translation-removed displacements below half
the cage's epsilon, no sheep), each of its paths re-checked with Proposition 2 for the
sheep our prediction carries along it. ``--full`` is the paper's size: 20 starts x 50
runs, baselines on all 20 starts.

Every run has a node budget, so a seed gives the same table on any machine: ``--max-nodes``
(default 200,000) for ours and (a), ``--baseline-nodes`` (default 20,000, about 30 s of
the Python baseline here) for (b); ``--max-nodes 0`` gives the paper's 30 s instead. Runs
go through the Dask engine (campaign_engine.py); ``runs.json`` in ``--output`` keeps every
run, ``--resume`` runs only the missing ones, ``--report`` prints the tables again.
Success rates carry 95 % intervals from a bootstrap over the starts (runs of one start
are not independent).
"""

from __future__ import annotations

import argparse
from collections import defaultdict
import functools
import json
import pathlib
import sys
import time

from campaign_engine import add_cluster_arguments, run_campaign
from herding_planner.planning.authors_code_baseline import (
    AuthorsCodePlanner,
    AuthorsCodeSettings,
    proposition_2_breaks,
)
from herding_planner.planning.maps import load_benchmark_environment
from herding_planner.planning.rrt_caging_planner import CagingPlanner, PlannerConfig
from herding_planner.planning.statistics_mode import random_start
from intervals import bootstrap_interval
from node_budget import add_budget_argument, UNBOUNDED_NODES
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
TEAM_SIZES = (4, 5, 6, 7)
TABLE2 = {  # row label: (file parameter, paper's (time, success) per team size)
    '1.0': ('0.5', [(1.7, 96), (2.0, 91), (3.1, 89), (4.3, 79)]),
    '0.9': ('0.45', [(2.8, 89), (2.9, 87), (1.5, 77), (4.3, 76)]),
    '0.8': ('0.4', [(2.9, 79), (3.3, 86), (1.8, 57), (2.7, 71)]),
    '0.7': ('0.35', [(3.7, 73), (3.5, 62), (3.3, 44), (9.9, 44)]),
    '0.6': ('0.3', [(7.1, 45), (2.9, 26), (3.5, 20), (8.6, 26)]),
}
TABLE2_GOAL = (-50.0, -20.0, -30.0, 0.0)
TABLE3 = {  # goal: (rectangle, paper's (time, success) per team size)
    '1': ((-50.0, -20.0, -30.0, 0.0), [(6.9, 87), (7.5, 91), (7.3, 80), (6.5, 86)]),
    '2': ((-50.0, 25.0, -30.0, 45.0), [(7.0, 87), (5.2, 90), (10.5, 69), (9.9, 96)]),
    '3': ((-10.0, 10.0, 10.0, 30.0), [(17.1, 16), (5.2, 1), (6.3, 2), (5.9, 2)]),
    '4': ((28.0, 28.0, 48.0, 48.0), [(2.9, 96), (5.3, 90), (7.4, 89), (4.7, 91)]),
}
# Every cell of both tables, in one fixed order: a cell's starts depend on its place here,
# not on which tables a run selects.
CELLS = [
    ('Table 2', f'gap/d {row}', f'narrow_passage_90deg_{param}.json', TABLE2_GOAL, paper)
    for row, (param, paper) in TABLE2.items()
] + [
    ('Table 3', f'goal {row}', 'random_polygons_really_planar.json', goal, paper)
    for row, (goal, paper) in TABLE3.items()
]
VARIANTS = ('guided', 'paper', 'authors_code')
LABELS = {
    'guided': 'ours (guided)',
    'paper': '(a) Algorithm 4',
    'authors_code': "(b) authors' code's rule",
}

_maps: dict = {}


def _map(env_file: str, goal: tuple):
    if (env_file, goal) not in _maps:
        _maps[env_file, goal] = load_benchmark_environment(env_file, goal=goal)
    return _maps[env_file, goal]


START_DRAWS = 5  # seeds tried for one start: (seed), (seed, 1), ... (seed, START_DRAWS - 1)


@functools.lru_cache(maxsize=64)
def _start(env_file: str, goal: tuple, n: int, sheep_count: int, start_seed: int):
    # A start is drawn anew from its seed for each of its runs; drawing one costs more than
    # planning from it (the statistics mode tries many sheep spots), so a worker keeps them.
    # A seed whose draw finds no caging formation in random_start's tries (rare with 4 herders
    # among obstacles) is followed by derived seeds, the same on every machine.
    for draw in range(START_DRAWS):
        rng = np.random.default_rng(start_seed if draw == 0 else (start_seed, draw))
        try:
            return random_start(_map(env_file, goal), n, sheep_count, rng)
        except RuntimeError:
            continue
    raise RuntimeError(f'no start of {n} herders from seed {start_seed} in {START_DRAWS} draws')


def plan_run(
    cell: int,
    env_file: str,
    variant: str,
    n: int,
    sheep_count: int,
    start: int,
    start_seed: int,
    run: int,
    timeout: float,
    max_nodes: int,
) -> dict:
    """One planner run from one start (in a Dask worker) as a row."""
    table, label, _, goal, _ = CELLS[cell]
    herding_map = _map(env_file, goal)
    herders, sheep = (a.copy() for a in _start(env_file, goal, n, sheep_count, start_seed))
    nodes = max_nodes or UNBOUNDED_NODES
    row = {
        'table': table,
        'cell': label,
        'variant': variant,
        'herders': n,
        'sheep': sheep_count,
        'start': start,
        'run': run,
    }
    if variant == 'authors_code':
        planner = AuthorsCodePlanner(
            herding_map, AuthorsCodeSettings(time_limit=timeout, max_nodes=nodes)
        )
        result = planner.plan(herders, sheep, seed=run)
        steps = result.steps
        breaks = (
            proposition_2_breaks(result.configurations, result.sheep, 1.0, 1.0)
            if result.success
            else 0
        )
        row.update(breaking_steps=breaks, steps=steps)
    else:
        config = PlannerConfig(
            herder_speed=1.0,
            sheep_speed=1.0,
            variant=variant,
            goal_test='sheep_and_herders',
            time_limit=timeout,
            max_nodes=nodes,
        )
        result = CagingPlanner(herding_map, config).plan(herders, sheep, seed=run)
        row.update(steps=result.steps)
    return dict(
        row,
        success=bool(result.success),
        seconds=result.planning_time,
        nodes=result.tree_size,
        reason=result.reason,
    )


def key_of(row: dict):
    return (
        row['table'],
        row['cell'],
        row['variant'],
        row['herders'],
        row['sheep'],
        row['start'],
        row['run'],
    )


def describe(row: dict) -> str:
    outcome = f'path in {row["seconds"]:.1f} s' if row['success'] else f'no path ({row["reason"]})'
    return (
        f'{row["table"]} {row["cell"]} {row["herders"]} robots, {LABELS[row["variant"]]}, start '
        f'{row["start"]} run {row["run"]}: {outcome}'
    )


def cell_text(rows: list[dict]) -> str:
    if not rows:
        return '(not run)'
    per_start: dict = {}
    for r in rows:
        per_start.setdefault(r['start'], []).append(r['success'])
    times = [r['seconds'] for r in rows if r['success']]
    rate = 100.0 * len(times) / len(rows)
    low, high = (
        100.0 * x for x in bootstrap_interval([np.mean(runs) for runs in per_start.values()])
    )
    spread = f' [{low:.0f}, {high:.0f}]' if len(per_start) > 1 else ''
    # Two decimals: the guided planner's paths take hundredths of a second.
    return f'{np.mean(times):.2f} s, {rate:.0f} %{spread}' if times else f'-, {rate:.0f} %{spread}'


def breaks_text(rows: list[dict]) -> str:
    found = [r for r in rows if r['success']]
    if not found:
        return '-'
    bad_paths = sum(r['breaking_steps'] > 0 for r in found)
    return (
        f'{sum(r["breaking_steps"] for r in found)} of {sum(r["steps"] for r in found)} steps; '
        f'{bad_paths} of {len(found)} paths'
    )


def report(rows: list[dict], sheep: int) -> str:
    """Return the tables in Markdown, every run of ``rows`` with ``sheep`` sheep."""
    by_cell: dict[tuple, list[dict]] = defaultdict(
        list
    )  # grouped once: the paper's size has 90,000 rows
    for r in rows:
        if r['sheep'] == sheep:
            by_cell[r['table'], r['cell'], r['herders'], r['variant']].append(r)
    measured = {(table, cell) for table, cell, _, _ in by_cell}
    lines = []
    for table in ('Table 2', 'Table 3'):
        cells = [c for c in CELLS if c[0] == table and (table, c[1]) in measured]
        if not cells:
            continue
        lines += [
            '',
            f'**{table}**, {sheep} sheep: mean time of the successful runs, success rate [95 % '
            'interval over starts]',
            '',
            "| cell | robots | ours (guided) | (a) Algorithm 4 | (b) authors' code's rule | "
            f'(b): steps breaking Prop. 2 | {"paper" if sheep == 1 else "paper (1 sheep)"} |',
            '|---|---:|---|---|---|---|---|',
        ]
        for _, label, _, _, paper in cells:
            for n, (paper_time, paper_rate) in zip(TEAM_SIZES, paper):
                mine = {v: by_cell.get((table, label, n, v), []) for v in VARIANTS}
                lines.append(
                    f'| {label} | {n} | {cell_text(mine["guided"])} | {cell_text(mine["paper"])} '
                    f'| {cell_text(mine["authors_code"])} | {breaks_text(mine["authors_code"])} | '
                    f'{paper_time:.1f} s, {paper_rate} % |'
                )
        pooled = [r for key, runs in by_cell.items() if key[0] == table for r in runs]
        lines += ['', totals_text(pooled, cells)]
    return '\n'.join(lines)


def totals_text(rows: list[dict], cells: list) -> str:
    """Return one sentence of a table's runs pooled over its cells, beside the paper's mean."""
    parts = []
    for variant in VARIANTS:
        runs = [r for r in rows if r['variant'] == variant]
        if runs:
            found = sum(r['success'] for r in runs)
            share = 100.0 * found / len(runs)
            parts.append(f'{LABELS[variant]} {found} of {len(runs)} runs ({share:.0f} %)')
    paper = [rate for *_, per_size in cells for _, rate in per_size]
    found_b = [r for r in rows if r['variant'] == 'authors_code' and r['success']]
    breaks = ''
    if found_b:
        breaking = sum(r['breaking_steps'] for r in found_b)
        steps = sum(r['steps'] for r in found_b)
        breaks = (
            f'; of the paths of (b), {sum(r["breaking_steps"] > 0 for r in found_b)} of '
            f'{len(found_b)} have a step that breaks Proposition 2 ({breaking} of {steps} steps)'
        )
    return (
        'Pooled over the cells: ' + ', '.join(parts)
        + f'; the paper, {np.mean(paper):.0f} % on average over its cells' + breaks + '.'
    )


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument(
        '--envs',
        type=pathlib.Path,
        default=ROOT.parent / 'shared' / 'envs',
        help='folder of the benchmark environments (default: ../shared/envs)',
    )
    parser.add_argument('--tables', type=int, nargs='+', default=[2, 3], choices=[2, 3])
    parser.add_argument('--starts', type=int, default=3, help='start formations per cell')
    parser.add_argument('--runs', type=int, default=2, help='guided runs per start')
    parser.add_argument(
        '--baseline-starts',
        type=int,
        default=1,
        help='starts per cell the baselines run on, one run each',
    )
    parser.add_argument('--variants', nargs='+', default=list(VARIANTS), choices=VARIANTS)
    parser.add_argument('--sheep', type=int, default=1, choices=[1, 2, 3])
    parser.add_argument(
        '--timeout',
        type=float,
        default=None,
        help='wall seconds per run: the limit with --max-nodes 0 (default 30), else only a cap '
        "against a runaway, far above the budget's need even on a shared machine (default 3600)",
    )
    add_budget_argument(parser, default=200_000, seconds=30.0)
    parser.add_argument(
        '--baseline-nodes',
        type=int,
        default=20_000,
        help='node budget of baseline (b) (default 20,000; 0: the time limit)',
    )
    parser.add_argument(
        '--full',
        action='store_true',
        help="the paper's size: 20 starts x 50 runs, the baselines on all 20 starts",
    )
    parser.add_argument('--seed', type=int, default=0, help='of the start formations')
    parser.add_argument('--output', type=pathlib.Path, default=pathlib.Path('output/rrt_tables'))
    add_cluster_arguments(parser, cores_per_mission=1)
    parser.add_argument(
        '--report', action='store_true', help='run nothing: print the tables of --output'
    )
    args = parser.parse_args(argv)
    args.timeout = args.timeout or (3600.0 if args.max_nodes else 30.0)
    if args.full:
        args.starts, args.runs, args.baseline_starts = 20, 50, 20
    return args


def runs(args) -> list:
    """(key, function, arguments) of every run the arguments ask for."""
    todo = []
    # Start by start over every cell: a run stopped part-way (they are resumable) leaves every
    # cell with its first starts, not the first cells with all of theirs.
    for s in range(args.starts):
        for c, (table, label, env_name, _, _) in enumerate(CELLS):
            if int(table.split()[1]) not in args.tables:
                continue
            for n in TEAM_SIZES:
                start_seed = args.seed * 1_000_003 + c * 10_007 + n * 101 + s
                for variant in args.variants:
                    count = (
                        args.runs
                        if variant == 'guided'
                        else (1 if s < args.baseline_starts else 0)
                    )
                    budget = args.baseline_nodes if variant == 'authors_code' else args.max_nodes
                    for r in range(count):
                        arguments = (
                            c,
                            str(args.envs / env_name),
                            variant,
                            n,
                            args.sheep,
                            s,
                            start_seed,
                            r,
                            args.timeout,
                            budget,
                        )
                        todo.append(
                            ((table, label, variant, n, args.sheep, s, r), plan_run, arguments)
                        )
    return todo


def main(argv=None) -> int:
    args = parse_args(argv)
    args.output.mkdir(parents=True, exist_ok=True)
    results = args.output / 'runs.json'
    if args.report:
        print(report(json.loads(results.read_text()), args.sheep))
        return 0
    if not args.envs.is_dir():
        sys.exit(f'no benchmark environments in {args.envs} (pass --envs)')
    todo = runs(args)
    budget = (
        f'{args.max_nodes} nodes per run' if args.max_nodes else f'{args.timeout:.0f} s per run'
    ) + (f', (b) {args.baseline_nodes} nodes' if args.baseline_nodes else '')
    print(
        f'Tables {" and ".join(map(str, args.tables))}: per cell {args.starts} starts x '
        f'{args.runs} guided runs, '
        f'baselines on {min(args.starts, args.baseline_starts)} starts; {args.sheep} sheep; '
        f'{budget}; output in {args.output}',
        flush=True,
    )
    started = time.perf_counter()
    rows = run_campaign(todo, results, args, key_of=key_of, describe=describe)
    wanted = {key for key, _, _ in todo}
    print(report([r for r in rows if key_of(r) in wanted], args.sheep))
    print(f'\nwall time {time.perf_counter() - started:.0f} s')
    return 0


if __name__ == '__main__':
    sys.exit(main())
