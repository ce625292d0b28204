#!/usr/bin/env python3
"""
Cage acquisition time for Algorithm 1 (smallest cage) and Algorithm 2 (fewest herders).

8 standby herders and 1..3 sheep placed at random near the middle of the 8 m x 5 m
field of lab_field.py, v_s/v_r = 0.25, 64 polygon orientations.
Run: scripts/run_benchmark.sh cage_acquisition [--runs N]
"""

import argparse
import time

from herding_planner.caging.cage_acquisition import (
    acquire_fewest_herders,
    acquire_smallest_cage,
    AcquisitionProblem,
)
from herding_planner.jit import warm_up_kernels
from lab_field import FIELD, HERDER_SPEED, random_sheep, SAFETY_MARGIN, STANDBY_HERDERS
import numpy as np


def main():
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--runs', type=int, default=20, help='sheep placements per cell')
    parser.add_argument('--seed', type=int, default=0)
    args = parser.parse_args()
    warm_up_kernels()  # loaded before the first timed call, as the planner node does
    rng = np.random.default_rng(args.seed)
    print(
        f'cage acquisition, 8 herders, 64 orientations, {args.runs} placements per cell; ms per '
        'call'
    )
    print(
        f'{"algorithm":>22} | {"sheep":>5} | {"median":>7} | {"p90":>7} | {"max":>7} | team sizes'
    )
    for name, run, target in (
        ('1 (smallest cage)', acquire_smallest_cage, 50),
        ('2 (fewest herders)', acquire_fewest_herders, 200),
    ):
        for m in (1, 2, 3):
            times, sizes = [], []
            for _ in range(args.runs):
                problem = AcquisitionProblem(
                    STANDBY_HERDERS,
                    random_sheep(m, rng),
                    0.25 * HERDER_SPEED,
                    HERDER_SPEED,
                    SAFETY_MARGIN,
                    FIELD,
                    orientations=64,
                )
                start = time.perf_counter()
                plan = run(problem)
                times.append((time.perf_counter() - start) * 1e3)
                sizes.append(plan.team_size if plan.feasible else 0)
            t = np.array(times)
            print(
                f'{name:>22} | {m:>5} | {np.median(t):7.1f} | {np.percentile(t, 90):7.1f} | '
                f'{t.max():7.1f} | {sorted(set(sizes))}   (target <= {target} ms)'
            )


if __name__ == '__main__':
    main()
