#!/usr/bin/env python3
"""Reproduce the paper's Tables 2 and 3 (RRT caging planner), ours beside the baseline.

The authors' statistics mode: random start formations of n = 4..7 herders (see
herding_planner/statistics_mode.py) with one sheep (--sheep 2 or 3 for the variant), goal
test "every sheep and every herder inside the goal rectangle", v_s = v_r (their 3 eps_r
safety rule). Environments come from shared/envs. Each run has a node budget
(``--max-nodes``, default 200,000: the same table on every run and machine), or with
``--max-nodes 0`` the paper's 30 s of wall time.

* Table 2: narrow_passage_90deg_<p>, gaps 10, 9, 8, 7, 6 (rows 1.0 ... 0.6),
  goal [-50, -20, -30, 0].
* Table 3: random_polygons_really_planar with four goals: the file's two
  statistics-mode rectangles, G3 = [-10, 10, 10, 30] in the middle of the map, the
  most densely surrounded 20 x 20 square we found (obstacles cover 31 % of the 8-unit
  ring around it and 26 % of its inside), and G4 = [28, 28, 48, 48], an open corner.

Each cell runs ``--starts`` start formations x ``--runs`` seeds of the guided planner
and, on the first ``--baseline-starts`` of the same starts, ``--baseline-runs`` seeds of
the plain Algorithm 4. ``--full`` is the paper's size (20 starts x 50 runs for both).
Runs go to ``--jobs`` processes.
Run: scripts/run_benchmark.sh rrt_tables [--tables 2 3] [--full]
"""
import argparse
import multiprocessing
import pathlib
import sys
import time

import numpy as np

from herding_planner.planning.maps import load_benchmark_environment
from herding_planner.planning.rrt_caging_planner import CagingPlanner, PlannerConfig
from herding_planner.planning.statistics_mode import random_start
from node_budget import UNBOUNDED_NODES, add_budget_argument

ROOT = pathlib.Path(__file__).resolve().parents[1]
TEAM_SIZES = (4, 5, 6, 7)
TABLE2 = {  # row label: (file parameter, paper's (time, success) per team size)
    "1.0": ("0.5", [(1.7, 96), (2.0, 91), (3.1, 89), (4.3, 79)]),
    "0.9": ("0.45", [(2.8, 89), (2.9, 87), (1.5, 77), (4.3, 76)]),
    "0.8": ("0.4", [(2.9, 79), (3.3, 86), (1.8, 57), (2.7, 71)]),
    "0.7": ("0.35", [(3.7, 73), (3.5, 62), (3.3, 44), (9.9, 44)]),
    "0.6": ("0.3", [(7.1, 45), (2.9, 26), (3.5, 20), (8.6, 26)]),
}
TABLE2_GOAL = (-50.0, -20.0, -30.0, 0.0)
TABLE3 = {  # goal: (rectangle, paper's (time, success) per team size)
    "1": ((-50.0, -20.0, -30.0, 0.0), [(6.9, 87), (7.5, 91), (7.3, 80), (6.5, 86)]),
    "2": ((-50.0, 25.0, -30.0, 45.0), [(7.0, 87), (5.2, 90), (10.5, 69), (9.9, 96)]),
    "3": ((-10.0, 10.0, 10.0, 30.0), [(17.1, 16), (5.2, 1), (6.3, 2), (5.9, 2)]),
    "4": ((28.0, 28.0, 48.0, 48.0), [(2.9, 96), (5.3, 90), (7.4, 89), (4.7, 91)]),
}

_planners: dict = {}


def _planner(env_file: str, goal: tuple, variant: str, max_nodes: int) -> CagingPlanner:
    key = (env_file, goal, variant, max_nodes)
    if key not in _planners:
        herding_map = load_benchmark_environment(env_file, goal=goal)
        config = PlannerConfig(herder_speed=1.0, sheep_speed=1.0, variant=variant,
                               goal_test="sheep_and_herders", time_limit=30.0,
                               max_nodes=max_nodes or UNBOUNDED_NODES)
        _planners[key] = CagingPlanner(herding_map, config)
    return _planners[key]


def _run(task):
    env_file, goal, variant, n, sheep_count, start_seed, run_seed, timeout, max_nodes = task
    planner = _planner(env_file, goal, variant, max_nodes)
    herders, sheep = random_start(planner.map, n, sheep_count, np.random.default_rng(start_seed))
    result = planner.plan(herders, sheep, time_limit=timeout, seed=run_seed)
    return task, result.success, result.planning_time, result.reason


def _cells(args, envs: pathlib.Path):
    cells = []
    if 2 in args.tables:
        for row, (param, paper) in TABLE2.items():
            cells.append(("Table 2", f"gap/d {row}", str(envs / f"narrow_passage_90deg_{param}.json"),
                          TABLE2_GOAL, paper))
    if 3 in args.tables:
        for row, (goal, paper) in TABLE3.items():
            cells.append(("Table 3", f"goal {row}", str(envs / "random_polygons_really_planar.json"),
                          goal, paper))
    return cells


def budget_text(args) -> str:
    if args.max_nodes:
        return f"{args.max_nodes} nodes per run (at most {args.timeout:.0f} s of wall time)"
    return f"{args.timeout:.0f} s limit"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", type=pathlib.Path, default=ROOT.parent / "shared" / "envs",
                        help="folder of the benchmark environments (default: ../shared/envs)")
    parser.add_argument("--tables", type=int, nargs="+", default=[2, 3], choices=[2, 3])
    parser.add_argument("--starts", type=int, default=3, help="start formations per cell")
    parser.add_argument("--runs", type=int, default=2, help="guided runs per start")
    parser.add_argument("--baseline-runs", type=int, default=1, help="Algorithm 4 runs per start")
    parser.add_argument("--baseline-starts", type=int, default=1,
                        help="starts per cell the baseline runs on (it mostly times out, 30 s a run)")
    parser.add_argument("--sheep", type=int, default=1, choices=[1, 2, 3])
    parser.add_argument("--timeout", type=float, default=None,
                        help="wall seconds per run: the limit with --max-nodes 0 (default 30), else a cap far "
                             "above the budget's need (default 600)")
    add_budget_argument(parser, default=200_000, seconds=30.0)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--full", action="store_true", help="the paper's size: 20 starts x 50 runs")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    args.timeout = args.timeout or (600.0 if args.max_nodes else 30.0)
    if args.full:
        args.starts, args.runs, args.baseline_runs, args.baseline_starts = 20, 50, 50, 20
    if not args.envs.is_dir():
        sys.exit(f"no benchmark environments in {args.envs} (pass --envs)")

    cells = _cells(args, args.envs)
    tasks = []
    for c, (_, _, env_file, goal, _) in enumerate(cells):
        for n in TEAM_SIZES:
            for s in range(args.starts):
                start_seed = args.seed * 1_000_003 + c * 10_007 + n * 101 + s
                baseline_runs = args.baseline_runs if s < args.baseline_starts else 0
                for variant, runs in (("guided", args.runs), ("paper", baseline_runs)):
                    for r in range(runs):
                        tasks.append((env_file, goal, variant, n, args.sheep, start_seed, r, args.timeout,
                                      args.max_nodes))
    print(f"{len(tasks)} planner runs on {args.jobs} processes: per cell {args.starts} starts x "
          f"{args.runs} guided runs, {min(args.starts, args.baseline_starts)} starts x {args.baseline_runs} "
          f"baseline runs; {args.sheep} sheep, {budget_text(args)}", flush=True)
    started = time.perf_counter()
    outcomes: dict = {}
    with multiprocessing.Pool(args.jobs) as pool:
        for k, (task, success, seconds, _reason) in enumerate(pool.imap_unordered(_run, tasks, chunksize=1)):
            env_file, goal, variant, n = task[:4]
            outcomes.setdefault((env_file, goal, variant, n), []).append((success, seconds))
            if (k + 1) % 50 == 0:
                print(f"  {k + 1}/{len(tasks)} runs, {time.perf_counter() - started:.0f} s", flush=True)

    def cell_text(key):
        runs = outcomes.get(key, [])
        if not runs:
            return "     (none)   "
        times = [t for ok, t in runs if ok]
        rate = 100.0 * len(times) / len(runs)
        return f"{np.mean(times):5.1f} s {rate:4.0f}%" if times else f"  -   {rate:4.0f}%"

    for table in ("Table 2", "Table 3"):
        rows = [c for c in cells if c[0] == table]
        if not rows:
            continue
        print(f"\n{table}: mean time of successful runs and success rate; per team size: "
              "ours (guided) / Algorithm 4 baseline / paper")
        print(f"{'':>11} | " + " | ".join(f"{f'{n} robots':^42}" for n in TEAM_SIZES))
        for _, label, env_file, goal, paper in rows:
            parts = [f"{cell_text((env_file, goal, 'guided', n))} / {cell_text((env_file, goal, 'paper', n))}"
                     f" / {pt:4.1f} s {ps:3d}%" for n, (pt, ps) in zip(TEAM_SIZES, paper)]
            print(f"{label:>11} | " + " | ".join(parts))
    print(f"\nwall time {time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
