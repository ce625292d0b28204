"""
The no-escape campaign: many full closed-loop missions, every escape counted from the logs.

    scripts/run_benchmark.sh no_escape_campaign [--maps lab_small lab_empty lab_clutter]
        [--sheep 1 2 3] [--modes wander escape away_from_goal] [--ratios 1 2 4 8] [--seeds 0]
        [--herders 6] [--fail-herder NAME:TIME] [--time-limit 900] [--output output/campaign]
        [--resume]
        [--workers N | --scheduler ADDRESS] [--report]

Each run is the demo command (the planner and the simulation over DDS, simulated time) on
one cell of maps x sheep counts x sheep modes x t_R/t_H x seeds, run through Dask
(campaign_engine.py: a local cluster of one mission per two cores by default, or a cluster
of machines with ``--scheduler``). From each run's mission log the caging core alone
decides, on the log's ground truth, whether a sheep was ever outside every cage after the
cage was acquired (mission_check.py): that is an *escape*, and it must be 0 in every run.
Printed per cell (seeds pooled): runs, missions completed, escapes, re-plans, and P_max
(median and largest of the monitor's 5 Hz samples). Drawn: the paper's Fig. 9, P_max by
mode and t_R/t_H as box plots (``p_max_by_mode_and_ratio.png``). Every run keeps its folder
(log, figures, node logs) under ``--output`` (on the machine that ran it); runs with an
escape are listed with the command that replays them. A long job: the defaults are 108
missions, hours on 2 cores. ``campaign.json`` is rewritten after every mission, and
``--resume`` skips the missions it already holds. Missions are submitted one seed and sheep
count at a time over every map, mode and ratio, so a campaign stopped half-way has covered
whole sheep counts.

A mission's time goes as t_H + t_R = (1 + t_R/t_H) t_H per step, so ``--time-limit`` is the
limit at t_R/t_H = 1 and a mission at ratio r gets ``time_limit * (1 + r) / 2``.
"""

from __future__ import annotations

import argparse
import itertools
import json
import pathlib
import shlex
import subprocess
import sys
import time

import matplotlib

matplotlib.use('Agg')
from campaign_engine import add_cluster_arguments, run_campaign  # noqa: E402, I100
from herding_bringup.mission_check import check_escapes  # noqa: E402
from herding_bringup.mission_log import read_mission_log  # noqa: E402
from herding_bringup.node_processes import stop_with_parent  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.strip().split('\n\n')[0])
    parser.add_argument('--maps', nargs='+', default=['lab_small', 'lab_empty', 'lab_clutter'])
    parser.add_argument('--sheep', nargs='+', type=int, default=[1, 2, 3])
    parser.add_argument('--modes', nargs='+', default=['wander', 'escape', 'away_from_goal'])
    parser.add_argument('--ratios', nargs='+', type=float, default=[1.0, 2.0, 4.0, 8.0])
    parser.add_argument('--seeds', nargs='+', type=int, default=[0])
    parser.add_argument('--herders', type=int, default=6)
    parser.add_argument(
        '--fail-herder',
        default='',
        metavar='NAME:TIME',
        help="in every mission, the demo's herder failure (e.g. herder_3:60, the paper's Fig. 15)",
    )
    parser.add_argument(
        '--time-limit',
        type=float,
        default=900.0,
        help='simulated seconds per mission at t_R/t_H = 1 (scaled by (1 + ratio) / 2)',
    )
    parser.add_argument('--output', type=pathlib.Path, default=pathlib.Path('output/campaign'))
    add_cluster_arguments(parser, cores_per_mission=2)
    parser.add_argument(
        '--report',
        action='store_true',
        help='run nothing: print the table and draw the figure from --output/campaign.json',
    )
    return parser.parse_args()


def demo_command(args, herding_map, sheep, mode, ratio, seed, out) -> list[str]:
    planner_seed = getattr(args, 'planner_seed', None)
    return (
        [
            'herding_demo',
            '--map',
            herding_map,
            '--herders',
            str(args.herders),
            '--sheep',
            str(sheep),
            '--modes',
            mode,
            '--ratio',
            f'{ratio:g}',
            '--seed',
            str(seed),
            '--time-limit',
            f'{args.time_limit * (1.0 + ratio) / 2.0:g}',
            '--quiet',
            '--output',
            str(out),
        ]
        + (['--fail-herder', args.fail_herder] if args.fail_herder else [])
        + (['--planner-seed', str(planner_seed)] if planner_seed is not None else [])
    )


def cell_of(row) -> tuple | None:
    """
    (map, sheep, mode, ratio, seed) of a finished mission's row.

    A row without a log counts as not run, so --resume runs it again.
    """
    if row.get('error'):
        return None
    return (row['map'], row['sheep'], row['mode'], float(row['ratio']), row['seed'])


def run_one(options: dict, executable: str, herding_map, sheep, mode, ratio, seed) -> dict:
    """One mission (in a Dask worker): the demo command, then its summary and log."""
    args = argparse.Namespace(**options)
    out = args.output / f'{herding_map}-{sheep}sheep-{mode}-ratio{ratio:g}-seed{seed}'
    command = demo_command(args, herding_map, sheep, mode, ratio, seed, out)
    started = time.monotonic()
    # The demo stops (and stops its nodes) if this worker dies, e.g. when the campaign is stopped.
    done = subprocess.run(
        [executable, *command[1:]], capture_output=True, text=True, preexec_fn=stop_with_parent
    )
    row = {
        'map': herding_map,
        'sheep': sheep,
        'mode': mode,
        'ratio': ratio,
        'seed': seed,
        'output': str(out),
        'replay': shlex.join(['scripts/run_demo.sh', *command[1:]]),
        'wall': time.monotonic() - started,
        'success': False,
        'escapes': None,
        'replans': None,
        'unsafe_steps': None,
        'p_max': [],
        'error': '',
    }
    try:
        summary = json.loads((out / 'summary.json').read_text())
        log = read_mission_log(out / 'mission.jsonl')
    except (OSError, ValueError) as exc:
        row['error'] = (
            f'no summary or log ({exc}); exit {done.returncode}: {done.stderr.strip()[-300:]}'
        )
        return row
    check = check_escapes(log)
    row.update(
        success=bool(summary['success']),
        escapes=check.escapes,
        judged_on=check.judged_on,
        replans=summary.get('replans'),
        steps=summary.get('steps'),
        unsafe_steps=summary.get('unsafe_steps'),
        caged=check.caged_from is not None,
        reason=summary.get('reason', ''),
        simulated=summary.get('simulated_time'),
        p_max=[c['p_max'] for c in log.cages if c.get('p_max') is not None],
        p_max_t=[c['t'] for c in log.cages if c.get('p_max') is not None],
    )
    if summary.get('stopped_by_signal'):
        # Stopped from outside (the campaign's own stop, a signal to its process group):
        # not a result of the mission; --resume runs it again.
        row['error'] = f'the demo was stopped by a signal ({row["reason"]}) before its end'
    return row


def cell_table(rows) -> list[str]:
    lines = [
        f'{"map":<20} {"sheep":>5} {"mode":<14} {"tR/tH":>5} {"runs":>4} {"done":>4} '
        f'{"escapes":>7} {"re-plans":>8} {"P_max med":>9} {"P_max max":>9}'
    ]
    key = lambda r: (r['map'], r['sheep'], r['mode'], r['ratio'])  # noqa: E731
    for cell, group in itertools.groupby(sorted(rows, key=key), key=key):
        group = list(group)
        values = np.concatenate(
            [np.asarray(r['p_max'], dtype=float) for r in group] or [np.zeros(0)]
        )
        escapes = sum(r['escapes'] or 0 for r in group)
        replans = [r['replans'] for r in group if r['replans'] is not None]
        lines.append(
            f'{cell[0]:<20} {cell[1]:>5} {cell[2]:<14} {cell[3]:>5g} {len(group):>4} '
            f'{sum(r["success"] for r in group):>4} {escapes:>7} '
            f'{(np.mean(replans) if replans else float("nan")):>8.1f} '
            f'{(np.median(values) if len(values) else float("nan")):>9.3f} '
            f'{(values.max() if len(values) else float("nan")):>9.3f}'
        )
    return lines


def fig9(rows, path: pathlib.Path) -> None:
    modes = sorted({r['mode'] for r in rows})
    ratios = sorted({r['ratio'] for r in rows})
    fig, axes = plt.subplots(
        1, len(modes), figsize=(4.5 * len(modes), 3.8), sharey=True, squeeze=False
    )
    for ax, mode in zip(axes[0], modes):
        data = [
            np.concatenate(
                [
                    np.asarray(r['p_max'], dtype=float)
                    for r in rows
                    if r['mode'] == mode and r['ratio'] == ratio
                ]
                or [np.zeros(0)]
            )
            for ratio in ratios
        ]
        ax.boxplot(data, tick_labels=[f'{r:g}' for r in ratios], showfliers=False)
        ax.set_title(f'{mode} sheep')
        ax.set_xlabel('t_R / t_H')
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel('P_max (5 Hz samples, all runs)')
    fig.suptitle('P_max by sheep mode and t_R/t_H (paper Fig. 9)')
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main() -> int:
    args = parse_args()
    from ament_index_python.packages import get_package_prefix

    executable = str(
        pathlib.Path(
            get_package_prefix('herding_bringup'), 'lib', 'herding_bringup', 'herding_demo'
        )
    )
    args.output.mkdir(parents=True, exist_ok=True)
    if args.report:
        return report(json.loads((args.output / 'campaign.json').read_text()), args.output)
    # Seeds outermost, then sheep counts, then t_R/t_H, mode and map: a campaign stopped
    # half-way has covered whole sheep counts on every map, not one map on everything.
    cells = [
        (herding_map, sheep, mode, ratio, seed)
        for seed, sheep, ratio, mode, herding_map in itertools.product(
            args.seeds, args.sheep, args.ratios, args.modes, args.maps
        )
    ]
    options = {
        'herders': args.herders,
        'time_limit': args.time_limit,
        'output': args.output,
        'fail_herder': args.fail_herder,
    }
    missions = [(cell, run_one, (options, executable, *cell)) for cell in cells]
    failure = f', {args.fail_herder.replace(":", " fails at ")} s' if args.fail_herder else ''
    print(
        f'no-escape campaign, {args.herders} herders per mission{failure}, output in '
        f'{args.output}',
        flush=True,
    )
    rows = run_campaign(
        missions, args.output / 'campaign.json', args, key_of=cell_of, describe=_progress
    )
    return report(rows, args.output)


def _progress(row: dict) -> str:
    state = row['error'] or (
        f'{"done" if row["success"] else "not done"}, escapes {row["escapes"]}, '
        f're-plans {row["replans"]}' + ('' if row['success'] else f' ({row["reason"]})')
    )
    return (
        f'{row["map"]} {row["sheep"]} sheep {row["mode"]} tR/tH {row["ratio"]:g} seed '
        f'{row["seed"]}: {state} [{row["wall"]:.0f} s]'
    )


def report(rows, output: pathlib.Path) -> int:
    print()
    print('\n'.join(cell_table(rows)))
    fig9(rows, output / 'p_max_by_mode_and_ratio.png')
    escaped = [r for r in rows if r['escapes']]
    broken = [r for r in rows if r['error']]
    print(
        f'\nmissions completed: {sum(r["success"] for r in rows)} of {len(rows)}; '
        f'runs with an escape: {len(escaped)}; runs without a log: {len(broken)}'
    )
    for r in escaped:
        print(
            f'  ESCAPE: seed {r["seed"]}, log {r["output"]}/mission.jsonl; replay: {r["replay"]}'
        )
    for r in broken:
        print(f'  NO LOG: {r["output"]}: {r["error"]}')
    print(f'figure: {output / "p_max_by_mode_and_ratio.png"}; rows: {output / "campaign.json"}')
    return 1 if escaped or broken else 0


if __name__ == '__main__':
    sys.exit(main())
