"""
The node budget the benchmarks plan with by default.

With it one seed gives one result (the same path, mission and table) on every run and
machine.

A planning attempt then ends after ``--max-nodes`` tree nodes rather than after a time
limit, which depends on the machine and on what else runs. ``--max-nodes 0`` restores
the running system's time limit. 20,000 nodes are about 10 s of search of the planner
before its compiled core (700-1,500 nodes per second on the project's 2-core machine),
the planner node's time limit per attempt; the compiled planner grows them in 1-3 s.
"""

from __future__ import annotations

import argparse

DEFAULT_NODES = 20_000
UNBOUNDED_NODES = 500_000  # PlannerConfig's default, for time-limited runs
NO_TIME_LIMIT = 1e9  # [s]: the budget binds first


def add_budget_argument(
    parser: argparse.ArgumentParser, default: int = DEFAULT_NODES, seconds: float = 10.0
):
    parser.add_argument(
        '--max-nodes',
        type=int,
        default=default,
        metavar='N',
        help=f'tree nodes per planning attempt (default {default}; the same seed then gives the '
        f'same result on any machine); 0: a time limit of {seconds:g} s instead',
    )


def limits(max_nodes: int, seconds: float) -> dict:
    """Return PlannerConfig's time_limit and max_nodes for a budget (0: the time limit)."""
    if max_nodes > 0:
        return {'time_limit': NO_TIME_LIMIT, 'max_nodes': max_nodes}
    return {'time_limit': seconds, 'max_nodes': UNBOUNDED_NODES}
