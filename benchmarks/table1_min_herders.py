#!/usr/bin/env python3
"""
Reproduce the paper's Table 1: the fewest herders that can form an initial cage.

Algorithm 2 (fewest herders) with 8 standby herders, v_r = 0.2 m/s, speed ratios
v_s/v_r = 0.10, 0.25, 0.40 and 1, 2, 3 sheep, on the scenario of lab_field.py.
Run: scripts/run_benchmark.sh table1_min_herders
"""

from herding_planner.caging.cage_acquisition import acquire_fewest_herders, AcquisitionProblem
from lab_field import (
    FIELD,
    HERDER_SPEED,
    random_sheep,
    SAFETY_MARGIN,
    sheep_layout,
    STANDBY_HERDERS,
)
import numpy as np

PAPER = {0.10: (3, 4, 4), 0.25: (4, 4, 6), 0.40: (4, 6, 8)}


def fewest(sheep: np.ndarray, ratio: float) -> int | None:
    problem = AcquisitionProblem(
        STANDBY_HERDERS, sheep, ratio * HERDER_SPEED, HERDER_SPEED, SAFETY_MARGIN, FIELD
    )
    plan = acquire_fewest_herders(problem)
    return plan.team_size if plan.feasible else None


def main():
    rng = np.random.default_rng(0)
    print('Table 1: minimal number of herders to form a cage (ours / paper)')
    print(
        '8 standby herders, 8 m x 5 m field, v_r = 0.2 m/s, d_CSM = 0.1 m; see '
        'benchmarks/lab_field.py'
    )
    print(
        f'{"v_s/v_r":>8} | {"1 sheep":>9} | {"2 sheep":>9} | {"3 sheep":>9} | '
        "random placements: most herders needed over 10 ('-': some placement had no cage)"
    )
    worse = 0
    for ratio, paper in PAPER.items():
        ours = [fewest(sheep_layout(m), ratio) for m in (1, 2, 3)]
        randomised = []
        for m in (1, 2, 3):
            sizes = [fewest(random_sheep(m, rng), ratio) for _ in range(10)]
            randomised.append('-' if None in sizes else str(max(sizes)))
        worse += sum(o is None or o > p for o, p in zip(ours, paper))
        cells = ' | '.join(f'{(str(o) if o else "-"):>4} / {p}' for o, p in zip(ours, paper))
        print(f'{ratio:>8.2f} | {cells} | {" ".join(randomised)}')
    print('cells needing more herders than the paper:', worse)


if __name__ == '__main__':
    main()
