#!/usr/bin/env python3
"""
Cage verification time per call: the compiled path beside gudhi's, in one run.

    scripts/run_benchmark.sh cage_verification [--calls 300] [--herders 3 16] [--sheep 1 10]
        [--plot output/benchmarks/cage_verification.png]

For n herders and m sheep, configurations are noisy rings of herders around the sheep
(most of them cages), as the planner meets them. Per cell: the median and 99th
percentile of one public ``verify_cage`` call (the compiled path; its report answers
``all_caged`` and ``min_margin`` at once and builds the per-sheep records when first read),
the median of the same call with every record read (``verify_cage(...).sheep``), of
``verify_cage_reference`` (gudhi's alpha complex; the code before the
compiled path), and of gudhi's own alpha complex with persistence for the same herders
(``AlphaComplex(points).create_simplex_tree()`` then ``compute_persistence()``), and
whether the two verifications agreed on every call. Times in microseconds.
"""

from __future__ import annotations

import argparse
import pathlib
import time

import gudhi
from herding_planner.caging.cage_comparison import differences
from herding_planner.caging.cage_verification import verify_cage, verify_cage_reference
import numpy as np


def configurations(n, m, count, rng):
    for _ in range(count):
        ring = rng.uniform(2.0, 4.0)
        angles = (np.arange(n) + rng.uniform(-0.3, 0.3, n)) * 2 * np.pi / n
        radii = ring * rng.uniform(0.85, 1.15, n)
        herders = np.c_[radii * np.cos(angles), radii * np.sin(angles)]
        r, a = rng.uniform(0, 0.5 * ring, m), rng.uniform(0, 2 * np.pi, m)
        yield herders, np.c_[r * np.cos(a), r * np.sin(a)]


def gudhi_persistence(herders, _sheep):
    tree = gudhi.AlphaComplex(points=herders).create_simplex_tree()
    tree.compute_persistence()
    return tree


def timed(function, configs) -> np.ndarray:
    for herders, sheep in configs[:20]:  # warm-up (and the kernels' cache load)
        function(herders, sheep)
    times = []
    for herders, sheep in configs:
        start = time.perf_counter_ns()
        function(herders, sheep)
        times.append(time.perf_counter_ns() - start)
    return np.array(times) / 1e3


def with_records(herders, sheep):
    return verify_cage(herders, sheep).sheep


# The issue's measurement of gudhi's path for 8 herders and 3 sheep, in microseconds: the
# yardstick that scales this machine's figures to the speed the 5 us target was set at.
ISSUE_REFERENCE_US = (80.0, 150.0)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.strip().split('\n\n')[0])
    parser.add_argument(
        '--calls', type=int, default=300, help='calls per cell and path (default 300)'
    )
    parser.add_argument('--herders', type=int, nargs=2, default=[3, 16], metavar=('FROM', 'TO'))
    parser.add_argument('--sheep', type=int, nargs=2, default=[1, 10], metavar=('FROM', 'TO'))
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument(
        '--plot',
        type=pathlib.Path,
        default=pathlib.Path('output/benchmarks/cage_verification.png'),
    )
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    print(f'cage verification, {args.calls} calls per cell; microseconds per call')
    print(
        f'{"n":>3} {"m":>3} | {"compiled med":>12} {"p99":>7} {"+records":>8} | '
        f'{"gudhi path med":>14} '
        f'{"p99":>7} | {"gudhi alpha+pers med":>20} | {"ratio":>6} | {"caged":>5} | agree'
    )
    rows = []
    for n in range(args.herders[0], args.herders[1] + 1):
        for m in range(args.sheep[0], args.sheep[1] + 1):
            configs = list(configurations(n, m, args.calls, rng))
            fast = timed(verify_cage, configs)
            records = timed(with_records, configs)
            reference = timed(verify_cage_reference, configs)
            persistence = timed(gudhi_persistence, configs)
            agree = all(
                not differences(verify_cage(h, s), verify_cage_reference(h, s)) for h, s in configs
            )
            caged = np.mean([verify_cage(h, s).all_caged for h, s in configs])
            row = (
                n,
                m,
                np.median(fast),
                np.percentile(fast, 99),
                np.median(reference),
                np.percentile(reference, 99),
                np.median(persistence),
                np.median(records),
            )
            rows.append(row)
            print(
                f'{n:>3} {m:>3} | {row[2]:12.1f} {row[3]:7.1f} {row[7]:8.1f} | '
                f'{row[4]:14.1f} {row[5]:7.1f} | '
                f'{row[6]:20.1f} | {row[4] / row[2]:5.1f}x | {100 * caged:4.0f}% | '
                f'{"yes" if agree else "NO"}',
                flush=True,
            )
    table = np.array(rows)
    small = table[(table[:, 0] <= 8) & (table[:, 1] <= 3)]
    print(
        f'\nn <= 8, m <= 3: compiled median at most {small[:, 2].max():.1f} us '
        f"(target 5 us on the issue's machine); below gudhi's alpha complex + persistence in "
        f'{int(np.sum(table[:, 2] < table[:, 6]))} of {len(table)} cells'
    )
    yardstick = table[(table[:, 0] == 8) & (table[:, 1] == 3)]
    if len(yardstick):
        slower = yardstick[0, 4] / np.array(ISSUE_REFERENCE_US)
        print(
            f"gudhi's path for 8 herders and 3 sheep: {yardstick[0, 4]:.0f} us here, "
            f'{ISSUE_REFERENCE_US[0]:.0f}-{ISSUE_REFERENCE_US[1]:.0f} us in the issue: this run '
            f"is {slower[1]:.1f}-{slower[0]:.1f}x slower; at the issue's speed the n <= 8, "
            f'm <= 3 compiled medians would be at most {small[:, 2].max() / slower[0]:.1f}-'
            f'{small[:, 2].max() / slower[1]:.1f} us'
        )
    _plot(table, args.plot)
    print(f'plot: {args.plot}')
    return 0


def _plot(table: np.ndarray, path: pathlib.Path) -> None:
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    path.parent.mkdir(parents=True, exist_ok=True)
    figure, axis = plt.subplots(figsize=(7, 4.5))
    for m, style in ((1, '-'), (3, '--'), (10, ':')):
        cells = table[table[:, 1] == m]
        if not len(cells):
            continue
        axis.plot(cells[:, 0], cells[:, 2], 'C0' + style, label=f'compiled, m={m}')
        axis.plot(cells[:, 0], cells[:, 4], 'C1' + style, label=f'gudhi path, m={m}')
        axis.plot(
            cells[:, 0], cells[:, 6], 'C2' + style, label=f'gudhi alpha + persistence, m={m}'
        )
    axis.set_xlabel('herders n')
    axis.set_ylabel('median time per call [us]')
    axis.set_yscale('log')
    axis.grid(True, which='both', alpha=0.3)
    axis.legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(path, dpi=120)


if __name__ == '__main__':
    raise SystemExit(main())
