#!/usr/bin/env python3
"""Cage verification time per call (median and p99) for n = 3..10 herders, m = 1..3 sheep.

Configurations are noisy rings of herders around the sheep (most of them cages), as
the planner meets them. Run: scripts/run_benchmark.sh cage_verification [--calls N]
"""
import argparse
import time

import numpy as np

from herding_planner.caging.cage_verification import verify_cage


def configurations(n, m, count, rng):
    for _ in range(count):
        ring = rng.uniform(2.0, 4.0)
        angles = (np.arange(n) + rng.uniform(-0.3, 0.3, n)) * 2 * np.pi / n
        radii = ring * rng.uniform(0.85, 1.15, n)
        herders = np.c_[radii * np.cos(angles), radii * np.sin(angles)]
        r, a = rng.uniform(0, 0.5 * ring, m), rng.uniform(0, 2 * np.pi, m)
        yield herders, np.c_[r * np.cos(a), r * np.sin(a)]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=2000, help="calls per cell (default 2000)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    print(f"cage verification, {args.calls} calls per cell; time per call in microseconds")
    print(f"{'n':>3} | " + " | ".join(f"m={m}: median    p99  caged" for m in (1, 2, 3)))
    for n in range(3, 11):
        cells = []
        for m in (1, 2, 3):
            configs = list(configurations(n, m, args.calls, rng))
            for herders, sheep in configs[:50]:   # warm-up
                verify_cage(herders, sheep)
            times, caged = [], 0
            for herders, sheep in configs:
                start = time.perf_counter_ns()
                report = verify_cage(herders, sheep)
                times.append(time.perf_counter_ns() - start)
                caged += report.all_caged
            t = np.array(times) / 1e3
            cells.append(f"{np.median(t):11.1f} {np.percentile(t, 99):6.1f} {100 * caged / len(configs):5.0f}%")
        print(f"{n:>3} | " + " | ".join(cells))
    print("target: median <= 100 us for n <= 8, m <= 3")


if __name__ == "__main__":
    main()
