"""
Replay the states where missions stalled, to see whether today's code gets out of them.

    scripts/run_benchmark.sh stuck_states [--states NAME ...] [--seeds 0 1 2]
        [--max-nodes 100000] [--time-limit 900] [--workers N] [--scheduler ADDRESS]
    scripts/run_benchmark.sh stuck_states --record [--states NAME ...]

Each stuck state (``tests/fixtures/stuck_states/index.yaml``) is a one-line planning log
(planning_log.py): the planning attempt a stalled mission made there, with its map, the
measured herders and sheep, and the planner's configuration. Per state this prints two
things: whether the planner, run again on that attempt as logged, finds a path now; and,
for each sheep seed, whether an offline mission (offline_mission.py) begun there with the
state's sheep behaviour reaches the goal, and with how many re-plans. Missions run through
the Dask engine (campaign_engine.py), one per core; every attempt has a node budget, so a
row repeats. To add a state: run the stalled mission with ``--planning-log FILE``, keep the
line of an attempt it made in the stall, and describe it in the index. A change of the
planner that changes its decisions (the tests replay each state to its logged one) is
followed by ``--record``: each state's attempt is run with today's code and its decision
written into the state's log, the state itself (map, herders, sheep, configuration) kept.
"""

from __future__ import annotations

import argparse
import dataclasses
import pathlib
import sys

from campaign_engine import add_cluster_arguments, guarded_row, outcome_text, run_campaign
from herding_planner.planning.planning_log import append, read, result_summary, same_decision
from node_budget import add_budget_argument
from offline_mission import run_mission
import yaml

SIMULATION_NODES = 100_000  # the simulation's planning_node_budget, which the campaigns use too
STATES = pathlib.Path(__file__).resolve().parents[1] / 'tests' / 'fixtures' / 'stuck_states'


def load_states(directory: pathlib.Path = STATES) -> list[dict]:
    """Return the index's entries, each with ``path``: its planning log."""
    states = yaml.safe_load((directory / 'index.yaml').read_text())
    for state in states:
        state['path'] = directory / state['log']
    return states


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.strip().split('\n\n')[0])
    parser.add_argument(
        '--states', nargs='+', default=None, help='names from the index (default all)'
    )
    parser.add_argument(
        '--seeds', type=int, nargs='+', default=[0, 1, 2], help='sheep seeds per state'
    )
    parser.add_argument(
        '--time-limit', type=float, default=900.0, help='simulated seconds per mission'
    )
    parser.add_argument('--output', type=pathlib.Path, default=pathlib.Path('output/stuck_states'))
    add_budget_argument(parser, default=SIMULATION_NODES)
    add_cluster_arguments(parser, cores_per_mission=1)
    parser.add_argument(
        '--record',
        action='store_true',
        help="run nothing else: write today's decision of each state's attempt into its log",
    )
    return parser.parse_args(argv)


def record(state: dict) -> str:
    """Run the state's attempt with today's code and log its decision; what changed."""
    (attempt,) = read(state['path'])
    result = attempt.run()
    if same_decision(attempt.result, result):
        return 'as logged'
    fresh = state['path'].with_suffix('.recording')
    fresh.unlink(missing_ok=True)
    append(fresh, dataclasses.replace(attempt, result=result_summary(result)))
    fresh.replace(state['path'])  # the old log stays whole until the new one is
    was, now = attempt.result, result_summary(result)
    return (
        f'recorded: {"path" if now["success"] else "no path"} of {now["steps"]} steps, tree '
        f'{now["tree_size"]} (was {"path" if was["success"] else "no path"} of {was["steps"]} '
        f'steps, tree {was["tree_size"]})'
    )


def mission(
    name: str, path: str, mode: str, ratio: float, seed: int, time_limit: float, max_nodes: int
) -> dict:
    """One offline mission from a stuck state (in a Dask worker), as a row."""
    return guarded_row(
        {'state': name, 'seed': seed},
        run_mission,
        start_from=f'{path}:0',
        mode=mode,
        ratio=ratio,
        seed=seed,
        time_limit=time_limit,
        max_nodes=max_nodes,
        quiet=True,
    )


def main(argv=None) -> int:
    args = parse_args(argv)
    states = [s for s in load_states() if args.states is None or s['name'] in args.states]
    if args.record:
        for state in states:
            print(f'{state["name"]}: {record(state)}')
        return 0
    print(f'{"state":<36} {"logged attempt":<24} {"replayed as logged":<24}')
    for state in states:
        (attempt,) = read(state['path'])
        result = attempt.run()
        logged = 'path' if attempt.result['success'] else 'no path'
        now = 'path' if result.success else 'no path'
        same = '' if same_decision(attempt.result, result) else ' (differs from the log)'
        print(f'{state["name"]:<36} {logged:<24} {now + same:<24}')
    args.output.mkdir(parents=True, exist_ok=True)
    missions = [
        (
            (s['name'], seed),
            mission,
            (
                s['name'],
                str(s['path']),
                s['mode'],
                float(s.get('ratio', 1.0)),
                seed,
                args.time_limit,
                args.max_nodes,
            ),
        )
        for s in states
        for seed in args.seeds
    ]
    rows = run_campaign(
        missions,
        args.output / 'missions.json',
        args,
        key_of=lambda r: None if r.get('error') else (r['state'], r['seed']),
        describe=_describe,
    )
    print(f'\n{"state":<36} {"missions":>8} {"done":>5} {"uncaged":>7} {"re-plans":>9}')
    for state in states:
        mine = [r for r in rows if r['state'] == state['name'] and not r['error']]
        print(
            f'{state["name"]:<36} {len(mine):>8} {sum(r["success"] for r in mine):>5} '
            f'{sum(r["uncaged"] for r in mine):>7} {" ".join(str(r["replans"]) for r in mine):>9}'
        )
    return 1 if any(r.get('error') or r.get('uncaged') for r in rows) else 0


def _describe(row: dict) -> str:
    return f'{row["state"]} seed {row["seed"]}: {outcome_text(row)}'


if __name__ == '__main__':
    sys.exit(main())
