#!/usr/bin/env python3
"""
How verification, planning and acquisition grow with the team.

N = 4, 6, 8, 12, 16 herders and m = 1, 2, 3, 5, 10 sheep.

    scripts/run_benchmark.sh scaling_study [--seeds 0 1 2] [--max-nodes 100000]
        [--plot output/benchmarks/scaling_study.png]

* verification: median time of one ``verify_cage`` call (rings of herders about their
  flock, as cage_verification.py; compiled up to 16 herders and 10 sheep);
* planning: the guided planner on Table 2's hardest passage (gap/d 0.6,
  narrow_passage_90deg_0.3) from the statistics mode's random starts, one per seed,
  with a node budget: success and mean time of the runs that found a path;
* acquisition: Algorithms 1 and 2 for 16 standby herders around the lab field of
  Table 1 and m sheep near its middle (64 orientations): median time.

Prints the tables, the fitted growth of the verification time (t ~ n^a per m) and writes
a plot.
"""

from __future__ import annotations

import argparse
import pathlib
import time

from cage_verification import configurations, timed
from herding_planner.caging.cage_acquisition import (
    acquire_fewest_herders,
    acquire_smallest_cage,
    AcquisitionProblem,
)
from herding_planner.caging.cage_verification import verify_cage
from herding_planner.jit import warm_up_kernels
from herding_planner.planning.maps import load_benchmark_environment
from herding_planner.planning.rrt_caging_planner import CagingPlanner, PlannerConfig
from herding_planner.planning.statistics_mode import random_start
from lab_field import FIELD, HERDER_SPEED, random_sheep, SAFETY_MARGIN
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
HERDERS = (4, 6, 8, 12, 16)
SHEEP = (1, 2, 3, 5, 10)


def verification_times(calls: int, rng) -> np.ndarray:
    table = np.zeros((len(HERDERS), len(SHEEP)))
    for i, n in enumerate(HERDERS):
        for j, m in enumerate(SHEEP):
            table[i, j] = np.median(timed(verify_cage, list(configurations(n, m, calls, rng))))
    return table


def planning_runs(env_file: pathlib.Path, seeds: list[int], max_nodes: int) -> dict:
    herding_map = load_benchmark_environment(str(env_file), goal=(-50.0, -20.0, -30.0, 0.0))
    results = {}
    for n in HERDERS:
        for m in SHEEP:
            runs = []
            for seed in seeds:
                try:
                    herders, sheep = random_start(
                        herding_map, n, m, np.random.default_rng(seed), tries=5000
                    )
                except RuntimeError:
                    continue  # no caging start of this size in the box
                planner = CagingPlanner(
                    herding_map,
                    PlannerConfig(
                        herder_speed=1.0,
                        sheep_speed=1.0,
                        goal_test='sheep_and_herders',
                        time_limit=1e9,
                        max_nodes=max_nodes,
                        seed=seed,
                    ),
                )
                started = time.perf_counter()
                result = planner.plan(herders, sheep)
                runs.append((result.success, time.perf_counter() - started))
            results[n, m] = runs
            found = [t for ok, t in runs if ok]
            print(
                f'  plan n={n:>2} m={m:>2}: {len(found)}/{len(runs)} found'
                + (f', mean {np.mean(found):.2f} s' if found else ''),
                flush=True,
            )
    return results


def acquisition_times(runs: int, rng) -> dict:
    standby = np.array(
        [[x, y] for x in np.linspace(0.5, 7.5, 5) for y in (0.4, 4.6)]
        + [[0.4, y] for y in (1.5, 2.5, 3.5)]
        + [[7.6, y] for y in (1.5, 2.5, 3.5)]
    )
    out = {}
    for m in SHEEP:
        for name, run in (
            ('Algorithm 1', acquire_smallest_cage),
            ('Algorithm 2', acquire_fewest_herders),
        ):
            times = []
            for _ in range(runs):
                problem = AcquisitionProblem(
                    standby,
                    random_sheep(m, rng, spread=0.3 * m**0.5 + 0.5),
                    0.25 * HERDER_SPEED,
                    HERDER_SPEED,
                    SAFETY_MARGIN,
                    FIELD,
                    orientations=64,
                )
                start = time.perf_counter()
                run(problem)
                times.append(time.perf_counter() - start)
            out[name, m] = 1e3 * float(np.median(times))
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.strip().split('\n\n')[0])
    parser.add_argument('--seeds', type=int, nargs='+', default=[0, 1, 2])
    parser.add_argument(
        '--max-nodes', type=int, default=100_000, help='node budget per planning run'
    )
    parser.add_argument('--calls', type=int, default=200, help='verification calls per cell')
    parser.add_argument('--acquisition-runs', type=int, default=5)
    parser.add_argument('--envs', type=pathlib.Path, default=ROOT.parent / 'shared' / 'envs')
    parser.add_argument(
        '--plot', type=pathlib.Path, default=pathlib.Path('output/benchmarks/scaling_study.png')
    )
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    warm_up_kernels()  # loaded before the first timed call, as the planner node does

    print('verification: median microseconds per verify_cage call')
    verification = verification_times(args.calls, rng)
    print(f'{"n":>4} | ' + ' | '.join(f'm={m:>2}' for m in SHEEP))
    for i, n in enumerate(HERDERS):
        print(f'{n:>4} | ' + ' | '.join(f'{verification[i, j]:5.1f}' for j in range(len(SHEEP))))
    exponents = [
        np.polyfit(np.log(HERDERS), np.log(verification[:, j]), 1)[0] for j in range(len(SHEEP))
    ]
    print(
        'fitted growth t ~ n^a: '
        + ', '.join(f'm={m}: a={a:.2f}' for m, a in zip(SHEEP, exponents))
    )

    print('\nacquisition: 16 standby herders, median ms per call')
    acquisition = acquisition_times(args.acquisition_runs, rng)
    for m in SHEEP:
        print(
            f'  m={m:>2}: Algorithm 1 {acquisition["Algorithm 1", m]:7.1f} ms, '
            f'Algorithm 2 {acquisition["Algorithm 2", m]:7.1f} ms'
        )

    print(f'\nplanning: gap/d 0.6, node budget {args.max_nodes}, seeds {args.seeds}')
    planning = planning_runs(
        args.envs / 'narrow_passage_90deg_0.3.json', args.seeds, args.max_nodes
    )
    _plot(verification, exponents, planning, args.plot)
    print(f'plot: {args.plot}')
    return 0


def _plot(verification, exponents, planning, path: pathlib.Path) -> None:
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    path.parent.mkdir(parents=True, exist_ok=True)
    figure, (left, middle, right) = plt.subplots(1, 3, figsize=(13, 4))
    for j, m in enumerate(SHEEP):
        left.plot(HERDERS, verification[:, j], 'o-', label=f'm={m} (n^{exponents[j]:.2f})')
        rates = [
            100 * np.mean([ok for ok, _ in planning[n, m]]) if planning[n, m] else np.nan
            for n in HERDERS
        ]
        times = [
            np.mean([t for ok, t in planning[n, m] if ok])
            if any(ok for ok, _ in planning[n, m])
            else np.nan
            for n in HERDERS
        ]
        middle.plot(HERDERS, times, 'o-', label=f'm={m}')
        right.plot(HERDERS, rates, 'o-', label=f'm={m}')
    left.set(
        xlabel='herders n',
        ylabel='median verify_cage [us]',
        xscale='log',
        yscale='log',
        title='verification',
    )
    middle.set(
        xlabel='herders n',
        ylabel='mean time to a path [s]',
        yscale='log',
        title='planning, gap/d 0.6',
    )
    right.set(
        xlabel='herders n',
        ylabel='runs that found a path [%]',
        ylim=(-5, 105),
        title='planning success',
    )
    for axis in (left, middle, right):
        axis.grid(True, which='both', alpha=0.3)
        axis.legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(path, dpi=110)


if __name__ == '__main__':
    raise SystemExit(main())
