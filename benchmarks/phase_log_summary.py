"""
Where a mission's cage wore: a phase log (offline_mission.py --phase-log) sampled in time.

    scripts/run_benchmark.sh phase_log_summary FILE [--every 10]

One line per ``--every`` seconds of simulated time: the measured cage margin beside the
plan's, the flock's centre, into how many cells the sheep's caging chains split it, the
area of the herders' convex hull (how large the cage is: a regular hexagon of side R has
2.6 R^2, and with 6 herders the ring arithmetic of rrt_samplers.smallest_cage_radius keeps
R / 2 - spread for a flock of that spread about its centre), and the scheduler's reason.
Then the hull area each kind of phase added in total, to see what shrank the cage (path
steps, widening moves), and the measured margin each kind took or gave back over its phases
(repulsion phases apart: there the herders stand and the flock moves). Last, the state the
log ends in, sheep by sheep: its caging chain, the chain's width omega, its distance to the
nearest herders and its margin; sheep whose chains differ are fenced apart (a thin cage
whose inner herders split the flock into cells).
Metres, seconds.
"""

from __future__ import annotations

import argparse
from collections import defaultdict
import json
import pathlib
import sys

from herding_planner.caging.cage_verification import verify_cage
import numpy as np
from scipy.spatial import ConvexHull, QhullError


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.strip().split('\n\n')[0])
    parser.add_argument('phase_log', type=pathlib.Path)
    parser.add_argument('--every', type=float, default=10.0, help='simulated seconds per line')
    return parser.parse_args(argv)


def hull_area(herders) -> float:
    """Area of the herders' convex hull [m^2]; 0 for fewer than three or collinear herders."""
    points = np.asarray(herders, dtype=float)
    if len(points) < 3:
        return 0.0
    try:
        return float(ConvexHull(points).volume)  # in the plane, .volume is the area
    except QhullError:  # collinear herders
        return 0.0


def phase_kind(reason: str) -> str:
    if reason.startswith('step'):
        return 'path steps'
    if 'widening' in reason:
        return 'widening moves'
    if 'acqui' in reason:
        return 'acquisition'
    return 'other'


def margin_kind(row: dict) -> str:
    """Kind of a phase for the margin it changed: the herders' moves, or the flock's alone."""
    return 'repulsion phases' if row.get('phase') == 'REPULSION' else phase_kind(row['reason'])


def summarise(rows: list[dict], every: float) -> list[str]:
    rows = [r for r in rows if 'herders' in r and 'sheep' in r]
    areas = [hull_area(r['herders']) for r in rows]
    lines = [
        '| t [s] | margin [m] | plan [m] | flock | hull [m^2] | cells | reason |',
        '|---:|---:|---:|---|---:|---:|---|',
    ]
    last = -np.inf
    for row, area in zip(rows, areas):
        if row['t'] - last < every:
            continue
        last = row['t']
        flock = np.mean(row['sheep'], axis=0)
        lines.append(
            f'| {row["t"]:.1f} | {row.get("measured_margin", float("nan")):.3f} | '
            f'{row.get("planned_margin", float("nan")):.3f} | ({flock[0]:.2f}, {flock[1]:.2f}) | '
            f'{area:.2f} | {cell_count(row)} | {row["reason"][:70]} |'
        )
    added = defaultdict(float)
    for k in range(len(rows) - 1):
        if len(rows[k]['herders']) == len(rows[k + 1]['herders']):
            added[phase_kind(rows[k]['reason'])] += areas[k + 1] - areas[k]
    lines += ['', 'hull area added, by the phase that moved the herders:']
    lines += [f'- {kind}: {area:+.3f} m^2' for kind, area in sorted(added.items())]
    margin = defaultdict(lambda: [0, 0.0])  # kind: [phases, measured margin added]
    for row, after in zip(rows, rows[1:]):
        if 'measured_margin' in row and 'measured_margin' in after:
            kind = margin[margin_kind(row)]
            kind[0] += 1
            kind[1] += after['measured_margin'] - row['measured_margin']
    lines += ['', 'measured margin added, by the phase in which it changed:']
    lines += [
        f'- {kind}: {added_m:+.3f} m in {n} phases ({1e3 * added_m / n:+.1f} mm each)'
        for kind, (n, added_m) in sorted(margin.items())
    ]
    return lines


def cell_count(row: dict) -> int:
    """Return into how many cells the sheep's caging chains split the flock of ``row``."""
    report = verify_cage(np.asarray(row['herders'], float), np.asarray(row['sheep'], float))
    return len({cage.chain for cage in report.sheep if cage.chain})


def final_state(row: dict) -> list[str]:
    """Each sheep's cage in the state of ``row``, and into how many cells the chains split it."""
    herders, sheep = np.asarray(row['herders'], float), np.asarray(row['sheep'], float)
    report = verify_cage(herders, sheep)
    lines = [
        f'the state at t = {row["t"]:.2f} s, sheep by sheep:',
        '',
        '| sheep | caged | chain | omega [m] | margin [m] | nearest herders [m] |',
        '|---:|---|---|---:|---:|---|',
    ]
    for k, (y, cage) in enumerate(zip(sheep, report.sheep)):
        distance = np.hypot(*(herders - y).T)
        nearest = ', '.join(f'{i}: {distance[i]:.3f}' for i in np.argsort(distance)[:3])
        chain = '-'.join(map(str, cage.chain)) or 'none'
        lines.append(
            f'| {k} | {"yes" if cage.caged else "no"} | {chain} | {cage.chain_width:.3f} | '
            f'{cage.margin:.4f} | {nearest} |'
        )
    lines += ['', f'the chains hold the flock in {cell_count(row)} cell(s)']
    return lines


def main(argv=None) -> int:
    args = parse_args(argv)
    with args.phase_log.open() as log:
        rows = [json.loads(line) for line in log if line.strip()]
    if not rows:
        print(f'{args.phase_log}: no phases', file=sys.stderr)
        return 1
    print('\n'.join(summarise(rows, args.every)))
    last = [r for r in rows if 'herders' in r and 'sheep' in r]
    if last:
        print('\n' + '\n'.join(final_state(last[-1])))
    return 0


if __name__ == '__main__':
    sys.exit(main())
