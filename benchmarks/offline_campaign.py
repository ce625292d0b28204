"""
The offline campaign: the no-escape campaign's cells as offline missions, many seeds each.

    scripts/run_benchmark.sh offline_campaign [--maps lab_small lab_empty lab_clutter]
        [--sheep 1 2 3] [--modes wander escape away_from_goal] [--ratios 1 2 4 8]
        [--seeds 0 1 2 3 4 5 6 7 8 9] [--herders 6] [--time-limit 900] [--max-nodes 20000]
        [--param NAME:=VALUE ...] [--output output/offline_campaign] [--resume]
        [--workers N | --scheduler ADDRESS] [--report]

Each mission is offline_mission.py's (the scheduler, the planner, the world and the sheep
models in one process, no DDS) with a node budget per planning attempt, so a cell and seed
give the same mission on every machine. They run through Dask (campaign_engine.py: one
mission per core on a local cluster by default). Escapes are judged on the simulated
world's true positions at 20 Hz. Printed per cell: missions, completed, instants with a
sheep outside every cage, re-plans (mean), simulated time (median), and the missions not
completed with their reason. ``campaign.json`` holds every mission's row; ``--resume``
runs only the missions it lacks (with the same ``--param`` settings: they are not part of
a row's key, so give other settings their own ``--output``). ``--time-limit`` scales with
t_R/t_H as in the no-escape campaign.
"""

from __future__ import annotations

import argparse
import itertools
import json
import pathlib
import sys

from campaign_engine import add_cluster_arguments, guarded_row, outcome_text, run_campaign
from node_budget import add_budget_argument
import numpy as np
from offline_mission import add_param_argument, run_mission


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.strip().split('\n\n')[0])
    parser.add_argument('--maps', nargs='+', default=['lab_small', 'lab_empty', 'lab_clutter'])
    parser.add_argument('--sheep', nargs='+', type=int, default=[1, 2, 3])
    parser.add_argument('--modes', nargs='+', default=['wander', 'escape', 'away_from_goal'])
    parser.add_argument('--ratios', nargs='+', type=float, default=[1.0, 2.0, 4.0, 8.0])
    parser.add_argument('--seeds', nargs='+', type=int, default=list(range(10)))
    parser.add_argument('--herders', type=int, default=6)
    parser.add_argument(
        '--time-limit',
        type=float,
        default=900.0,
        help='simulated seconds per mission at t_R/t_H = 1 (scaled by (1 + ratio) / 2)',
    )
    add_budget_argument(parser)
    add_param_argument(parser)
    parser.add_argument(
        '--output', type=pathlib.Path, default=pathlib.Path('output/offline_campaign')
    )
    add_cluster_arguments(parser, cores_per_mission=1)
    parser.add_argument(
        '--report', action='store_true', help='run nothing: print the table of --output'
    )
    return parser.parse_args(argv)


def mission(
    herding_map: str,
    sheep: int,
    mode: str,
    ratio: float,
    seed: int,
    herders: int,
    time_limit: float,
    max_nodes: int,
    parameters: dict | None = None,
) -> dict:
    """Run one offline mission, in a Dask worker, and return its campaign row."""
    row = {'map': herding_map, 'sheep': sheep, 'mode': mode, 'ratio': ratio, 'seed': seed}
    return guarded_row(
        row,
        run_mission,
        map_spec=herding_map,
        herders=herders,
        sheep=sheep,
        mode=mode,
        ratio=ratio,
        seed=seed,
        time_limit=time_limit * (1.0 + ratio) / 2.0,
        max_nodes=max_nodes,
        parameters=parameters,
        quiet=True,
    )


def key_of(row: dict):
    return (
        None
        if row.get('error')
        else (row['map'], row['sheep'], row['mode'], float(row['ratio']), row['seed'])
    )


def describe(row: dict) -> str:
    cell = (
        f'{row["map"]} {row["sheep"]} sheep {row["mode"]} tR/tH {row["ratio"]:g} '
        f'seed {row["seed"]}'
    )
    return f'{cell}: {outcome_text(row)}'


def cell_table(rows: list[dict]) -> list[str]:
    lines = [
        f'{"map":<20} {"sheep":>5} {"mode":<14} {"tR/tH":>5} {"runs":>4} {"done":>4} '
        f'{"uncaged":>7} {"re-plans":>8} {"sim. s":>7}'
    ]
    key = lambda r: (r['map'], r['sheep'], r['mode'], r['ratio'])  # noqa: E731
    for cell, group in itertools.groupby(sorted(rows, key=key), key=key):
        group = [r for r in group if not r['error']]
        if not group:
            continue
        lines.append(
            f'{cell[0]:<20} {cell[1]:>5} {cell[2]:<14} {cell[3]:>5g} {len(group):>4} '
            f'{sum(r["success"] for r in group):>4} {sum(r["uncaged"] for r in group):>7} '
            f'{np.mean([r["replans"] for r in group]):>8.1f} '
            f'{np.median([r["simulated"] for r in group]):>7.0f}'
        )
    return lines


def report(rows: list[dict]) -> int:
    print('\n'.join(cell_table(rows)))
    ran = [r for r in rows if not r['error']]
    done = sum(r['success'] for r in ran)
    uncaged = [r for r in ran if r['uncaged']]
    print(
        f'\nmissions completed: {done} of {len(ran)} ({100 * done / max(1, len(ran)):.1f} %); '
        f'missions with a sheep outside every cage: {len(uncaged)}; crashed: '
        f'{len(rows) - len(ran)}'
    )
    for r in ran:
        if not r['success']:
            print(f'  not done: {describe(r)}')
    for r in rows:
        if r['error']:
            print(f'  crashed: {describe(r)}')
    return 1 if uncaged or len(ran) < len(rows) else 0


def main(argv=None) -> int:
    args = parse_args(argv)
    args.output.mkdir(parents=True, exist_ok=True)
    results = args.output / 'campaign.json'
    if args.report:
        return report(json.loads(results.read_text()))
    cells = [
        (herding_map, sheep, mode, ratio, seed)
        for seed, sheep, ratio, mode, herding_map in itertools.product(
            args.seeds, args.sheep, args.ratios, args.modes, args.maps
        )
    ]
    parameters = dict(args.parameters)
    missions = [
        (cell, mission, (*cell, args.herders, args.time_limit, args.max_nodes, parameters))
        for cell in cells
    ]
    settings = ''.join(f', {name}:={value}' for name, value in parameters.items())
    print(
        f'offline campaign, {args.herders} herders, node budget {args.max_nodes}{settings}, '
        f'output in {args.output}',
        flush=True,
    )
    rows = run_campaign(missions, results, args, key_of=key_of, describe=describe)
    print()
    return report(rows)


if __name__ == '__main__':
    sys.exit(main())
