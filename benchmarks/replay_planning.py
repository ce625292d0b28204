"""
Replay a mission's planning attempts offline, from the planner's planning log.

    scripts/run_benchmark.sh replay_planning output/demo-.../planning.jsonl [--attempts 0 3]
        [--max-nodes N]

Each attempt is run again in this process with the map, request and configuration the planner
logged (planning_log.py), and the result is set beside the logged one: the same verdict, to the bit
the same path, and a tree of the same size ("same"), or not. Under a node budget (the simulation's
``planning_node_budget``) every attempt must replay the same on any machine, and so must any
attempt that ended before its time limit; one that timed out searches for as long again ("timed
out": not comparable). ``--max-nodes`` replays under another budget instead: what a larger search
would have found from the same state. Exit code 1 if an attempt that must replay the same did not.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys

from herding_planner.planning.planning_log import read, result_summary, same_decision
from node_budget import limits


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.strip().split('\n\n')[0])
    parser.add_argument('log', help='a planning log (planning.jsonl)')
    parser.add_argument(
        '--attempts',
        type=int,
        nargs='+',
        default=None,
        help='attempt numbers (from 0; default all)',
    )
    parser.add_argument(
        '--max-nodes', type=int, default=0, help='> 0: replay with this node budget instead'
    )
    return parser.parse_args(argv)


def main(argv=None) -> int:
    args = parse_args(argv)
    attempts = read(args.log)
    numbers = args.attempts if args.attempts is not None else range(len(attempts))
    differ = 0
    print(f'{"attempt":>7} {"t [s]":>8} {"budget":>8}  {"logged":<32} {"replayed":<32} same')
    for k in numbers:
        if not 0 <= k < len(attempts):
            print(f'no attempt {k}: the log has {len(attempts)}', file=sys.stderr)
            return 2
        attempt = attempts[k]
        if args.max_nodes > 0:
            attempt = dataclasses.replace(
                attempt,
                config=dataclasses.replace(
                    attempt.config,
                    **limits(args.max_nodes, attempt.config.time_limit),
                    time_clock='wall',
                    wall_time_cap=None,
                ),
            )
        result = attempt.run()
        logged, replayed = attempt.result or {}, result_summary(result)
        same = bool(logged) and same_decision(logged, result)
        exact = args.max_nodes <= 0 and attempts[k].replays_exactly
        differ += exact and not same
        print(
            f'{k:>7} {attempt.time:>8.2f} {attempt.config.max_nodes:>8}  {_outcome(logged):<32} '
            f'{_outcome(replayed):<32} {_same_label(same, exact or args.max_nodes > 0)}'
        )
        if not result.success:
            print(f'{"":>27}replay: {result.reason}')
    return 1 if differ else 0


def _same_label(same: bool, comparable: bool) -> str:
    return 'yes' if same else 'no' if comparable else 'timed out'


def _outcome(summary: dict) -> str:
    if not summary:
        return '(not logged)'
    if summary['success']:
        kind = 'partial path' if summary.get('partial') else 'path'
        return f'{kind} {summary["steps"]} steps, {summary["tree_size"]} nodes'
    return f'failed, {summary["tree_size"]} nodes'


if __name__ == '__main__':
    sys.exit(main())
