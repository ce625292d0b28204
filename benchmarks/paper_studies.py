"""
The paper's experiments as studies of reproduce_paper.py.

Each one a list of runs for the Dask engine (campaign_engine.py) and a section of the report
(Markdown and PNG figures).

* ``tables``: Tables 2-3 (rrt_tables.py): the guided planner, baselines (a) and (b), and
  Table 2 with 2 and 3 sheep.
* ``table1``: Table 1 and Fig. 8: the fewest herders of Algorithm 2 for the fixed layout
  and as a distribution over random sheep placements (table1_min_herders.py).
* ``fig9``: 4 herders, 1 sheep, on each of three lab maps one planned path (one planner
  seed), executed by offline missions for wander, escape and away_from_goal at t_R/t_H 1,
  2, 4, 8; P_max per mode and ratio.
* ``fig11``: 6 herders with 1, 2 and 3 sheep (lab_corridor, the paper's map 4 in spirit);
  ``fig12``: 4-8 herders with 1 sheep (lab_empty); both wander at t_R/t_H 4, as the paper.
* ``fig13_14``: 4 herders, 1 sheep through lab_narrow_passage: P_max while the team is
  deformed against while it is not.
* ``fig15``: the two failure cases (7 herders, 2 sheep, lab_narrow_passage, herder 3 at
  60 s; 5 herders, 1 sheep, lab_small, herder 2 at 15 s, as its mission ends before
  60 s): P_max before and after the failure.

Missions are offline_mission.py's (the scheduler, the planner and the simulated world in
one process, no DDS), on the simulation's node budget of 100,000 nodes per attempt, P_max
of the true flock sampled at 5 Hz. A mission's planner seed is fixed per configuration
(the paper repeats one planned path), its sheep seed varies; a step of the path that is
unsafe for the measured flock is handled as the running system does (held, taken in
part, or re-planned) and counted (``unsafe_steps``).

``fig9_closed_loop``, ``fig13_14_closed_loop`` and ``fig15_closed_loop`` run the same cells
as closed-loop missions: the demo, every node over DDS, P_max as the planner's cage status
reports it, escapes judged on the log's ground truth.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from dataclasses import dataclass
import itertools
import pathlib

import matplotlib

matplotlib.use('Agg')
from campaign_engine import guarded_row, outcome_text  # noqa: E402, I100
from herding_bringup.mission_log import read_mission_log  # noqa: E402
from intervals import bootstrap_interval  # noqa: E402
from lab_field import random_sheep, sheep_layout  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import no_escape_campaign  # noqa: E402
import numpy as np  # noqa: E402
from offline_mission import formation_width, run_mission  # noqa: E402
import rrt_tables  # noqa: E402
from table1_min_herders import fewest  # noqa: E402
from table1_min_herders import PAPER as TABLE1_PAPER  # noqa: E402

OFFLINE_NODES = 100_000  # per planning attempt: the simulation's budget
P_MAX_RATE = 5.0  # [Hz], the planner node's cage monitor rate
TIME_LIMIT = 900.0  # simulated seconds at t_R/t_H = 1, scaled by (1 + ratio) / 2
MODES = ('wander', 'escape', 'away_from_goal')
RATIOS = (1.0, 2.0, 4.0, 8.0)


@dataclass(frozen=True)
class Study:
    name: str
    title: str
    runs: Callable[[bool, pathlib.Path], list]  # quick, output -> [(key, function, arguments)]
    section: Callable[[list[dict], pathlib.Path], str]  # rows, figure folder -> Markdown
    key_of: Callable[[dict], Hashable | None]
    describe: Callable[[dict], str]
    size: Callable[[bool], str]  # quick -> what is run, in words
    cores_per_run: int = 1  # a closed-loop mission needs two


# ---------------------------------------------------------------------------------- missions


def mission(
    study: str,
    herding_map: str,
    herders: int,
    sheep: int,
    mode: str,
    ratio: float,
    seed: int,
    fail: str = '',
) -> dict:
    """Run one offline mission, in a Dask worker, and return its row."""
    row = {
        'study': study,
        'map': herding_map,
        'herders': herders,
        'sheep': sheep,
        'mode': mode,
        'ratio': ratio,
        'seed': seed,
        'fail': fail,
    }
    return guarded_row(
        row,
        run_mission,
        map_spec=herding_map,
        herders=herders,
        sheep=sheep,
        mode=mode,
        ratio=ratio,
        seed=seed,
        planner_seed=0,
        fail=fail,
        time_limit=TIME_LIMIT * (1.0 + ratio) / 2.0,
        max_nodes=OFFLINE_NODES,
        p_max_rate=P_MAX_RATE,
        quiet=True,
    )


def closed_loop_mission(
    study: str,
    herding_map: str,
    herders: int,
    sheep: int,
    mode: str,
    ratio: float,
    seed: int,
    fail: str,
    output: str,
) -> dict:
    """
    Run one closed-loop mission and return it as a row like an offline mission's.

    The mission is the demo (every node over DDS, in a Dask worker); escapes are judged on the
    log's ground truth (mission_check.py), unsafe steps counted by the planner (its herding
    action's result).
    """
    from ament_index_python.packages import get_package_prefix

    executable = str(
        pathlib.Path(
            get_package_prefix('herding_bringup'), 'lib', 'herding_bringup', 'herding_demo'
        )
    )
    fail_herder = f'herder_{fail}' if fail else ''
    options = {
        'herders': herders,
        'time_limit': TIME_LIMIT,
        'output': pathlib.Path(output) / study,
        'fail_herder': fail_herder,
        'planner_seed': 0,
    }
    row = no_escape_campaign.run_one(options, executable, herding_map, sheep, mode, ratio, seed)
    if not row['error']:
        row['team_width'] = team_widths(pathlib.Path(row['output']) / 'mission.jsonl', row)
    return dict(
        row,
        study=study,
        herders=herders,
        fail=fail,
        uncaged=row['escapes'] or 0,
    )


def team_widths(log_path: pathlib.Path, row: dict) -> list[float]:
    """
    Return the team's width at each P_max sample of a closed-loop row, from its log [m].

    The herders where safety is judged (the ground truth when the log has it) at the last
    pose record up to the sample; herders not seen there are left out.
    """
    log = read_mission_log(log_path)
    herders, _ = log.judged_positions()
    widths = []
    for t in row['p_max_t']:
        at = herders[max(0, int(np.searchsorted(log.times, t, side='right')) - 1)]
        widths.append(round(formation_width(at[np.isfinite(at).all(axis=1)]), 4))
    return widths


def mission_key(row: dict):
    if row.get('error'):
        return None
    return (
        row['study'],
        row['map'],
        row['herders'],
        row['sheep'],
        row['mode'],
        float(row['ratio']),
        row['seed'],
        row['fail'],
    )


def mission_text(row: dict) -> str:
    fail = f', herder {row["fail"].replace(":", " fails at ")} s' if row['fail'] else ''
    if 'escapes' not in row:
        outcome = outcome_text(row)
    else:  # a closed-loop mission: escapes as the log's ground truth shows them
        outcome = row['error'] or (
            f'{"done" if row["success"] else "NOT DONE"}, {row["steps"]} steps, '
            f'{row["replans"]} re-plans, escapes {row["escapes"]}'
        )
    return (
        f'{row["study"]}: {row["map"]}, {row["herders"]} herders, {row["sheep"]} sheep, '
        f'{row["mode"]}, t_R/t_H {row["ratio"]:g}{fail}, seed {row["seed"]}: {outcome}'
    )


def missions(study: str, cells, seeds, output: pathlib.Path | None = None) -> list:
    """
    (key, function, arguments) per cell (map, herders, sheep, mode, ratio, fail) and seed.

    Offline missions, or with an ``output`` folder for their logs closed-loop ones.
    """
    out = []
    for seed, (herding_map, herders, sheep, mode, ratio, fail) in itertools.product(seeds, cells):
        arguments = (study, herding_map, herders, sheep, mode, float(ratio), seed, fail)
        run, extra = (mission, ()) if output is None else (closed_loop_mission, (str(output),))
        out.append(
            (
                (study, herding_map, herders, sheep, mode, float(ratio), seed, fail),
                run,
                arguments + extra,
            )
        )
    return out


def unsafe_text(group: list[dict]) -> str:
    counts = [r['unsafe_steps'] for r in group]
    return '-' if None in counts else str(sum(counts))


def mean_text(values) -> str:
    """'mean [95 % interval over seeds]' of per-mission values."""
    if not len(values):
        return '-'
    low, high = bootstrap_interval(values)
    return (
        f'{np.mean(values):.3f} [{low:.3f}, {high:.3f}]'
        if len(values) > 1
        else f'{np.mean(values):.3f}'
    )


def ran(rows: list[dict]) -> list[dict]:
    return [r for r in rows if not r.get('error') and r.get('p_max')]


def done_text(group: list[dict]) -> str:
    escapes = sum(r['uncaged'] > 0 for r in group)
    return f'{sum(r["success"] for r in group)} of {len(group)}' + (
        f', {escapes} with a sheep uncaged' if escapes else ''
    )


# ---------------------------------------------------------------------------------- Fig. 9

FIG9_MAPS = ('lab_small', 'lab_empty', 'lab_clutter')


def fig9_runs(quick: bool, output: pathlib.Path) -> list:
    ratios = (1.0, 8.0) if quick else RATIOS
    cells = [(m, 4, 1, mode, r, '') for m in FIG9_MAPS for mode in MODES for r in ratios]
    return missions('fig9', cells, range(2) if quick else range(20))


def fig9_closed_loop_runs(quick: bool, output: pathlib.Path) -> list:
    if quick:
        return missions(
            'fig9_closed_loop', [('lab_small', 4, 1, 'wander', 1.0, '')], range(1), output
        )
    cells = [(m, 4, 1, mode, r, '') for m in FIG9_MAPS for mode in MODES for r in RATIOS]
    return missions('fig9_closed_loop', cells, range(5), output)


def fig9_section(rows: list[dict], figures: pathlib.Path) -> str:
    return _fig9(rows, figures, 'fig9_p_max_by_mode_and_ratio', 'offline missions')


def fig9_closed_loop_section(rows: list[dict], figures: pathlib.Path) -> str:
    return _fig9(rows, figures, 'fig9_closed_loop_p_max_by_mode_and_ratio', 'closed-loop missions')


def _fig9(rows: list[dict], figures: pathlib.Path, name: str, what: str) -> str:
    rows = ran(rows)
    lines = [
        "| map | t_R/t_H | mode | missions done | P_max: mean of the missions' means [95 %] | "
        'P_max 5-95 % of samples | unsafe steps | re-plans |',
        '|---|---:|---|---|---|---|---:|---:|',
    ]
    higher = wider = compared = 0
    for herding_map in FIG9_MAPS:
        for ratio in sorted({r['ratio'] for r in rows}):
            stats = {}
            for mode in MODES:
                group = [
                    r
                    for r in rows
                    if r['map'] == herding_map and r['ratio'] == ratio and r['mode'] == mode
                ]
                if not group:
                    continue
                samples = np.concatenate([r['p_max'] for r in group])
                low, high = np.percentile(samples, [5, 95])
                mission_means = [np.mean(r['p_max']) for r in group]
                stats[mode] = (np.mean(mission_means), high - low)
                lines.append(
                    f'| {herding_map} | {ratio:g} | {mode} | {done_text(group)} | '
                    f'{mean_text(mission_means)} | {low:.3f}-{high:.3f} | '
                    f'{unsafe_text(group)} | {sum(r["replans"] for r in group)} |'
                )
            if 'escape' in stats and 'wander' in stats:
                compared += 1
                higher += stats['escape'][0] > stats['wander'][0]
                wider += stats['escape'][1] > stats['wander'][1]
    _fig9_plot(rows, figures / f'{name}.png', what)
    finding = (
        "The paper's finding, escape's mean P_max above wander's at every t_R/t_H, holds in "
        f"{higher} of {compared} (map, t_R/t_H) cells here; escape's range of P_max (5-95 %) is "
        f'the wider in {wider} of {compared}.'
        if compared
        else "No cell here ran both escape and wander: the paper's finding "
        "(escape's mean P_max above wander's) cannot be judged."
    )
    finding += (
        " The two escape models differ: the paper's sheep heads for the closest edge of its "
        'cage, ours for the midpoint of the longest edge of its caging chain '
        "(sheep_behaviours.py), the cage's weakest point and the point of that edge farthest from "
        'its two herders, where their potential is lowest; a sheep heading there need not feel '
        'more of it than a wandering one.'
    )
    return '\n'.join([finding, '', *lines, '', f'![Fig. 9]({name}.png)'])


def _fig9_plot(rows, path: pathlib.Path, what: str) -> None:
    ratios = sorted({r['ratio'] for r in rows})
    fig, axes = plt.subplots(
        1, len(FIG9_MAPS), figsize=(5 * len(FIG9_MAPS), 4), sharey=True, squeeze=False
    )
    for axis, herding_map in zip(axes[0], FIG9_MAPS):
        for k, mode in enumerate(MODES):
            data = [
                np.concatenate(
                    [
                        r['p_max']
                        for r in rows
                        if r['map'] == herding_map and r['mode'] == mode and r['ratio'] == ratio
                    ]
                    or [np.zeros(0)]
                )
                for ratio in ratios
            ]
            positions = np.arange(len(ratios)) * (len(MODES) + 1) + k
            boxes = axis.boxplot(
                data,
                positions=positions,
                widths=0.8,
                patch_artist=True,
                flierprops={'ms': 2},
                medianprops={'color': 'k'},
            )
            for box in boxes['boxes']:
                box.set_facecolor(f'C{k}')
            axis.plot([], [], 's', color=f'C{k}', label=mode)
        axis.set_xticks(np.arange(len(ratios)) * (len(MODES) + 1) + 1, [f'{r:g}' for r in ratios])
        axis.set_xlabel('t_R / t_H')
        axis.set_title(herding_map)
    axes[0][0].set_ylabel('P_max (5 Hz samples, all seeds)')
    axes[0][0].legend()
    fig.suptitle(
        f'P_max by sheep mode and t_R/t_H: 4 herders, 1 sheep, one path per map, {what} (paper '
        'Fig. 9)'
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ---------------------------------------------------------------------------------- Figs. 11, 12


def fig11_runs(quick: bool, output: pathlib.Path) -> list:
    return missions(
        'fig11',
        [('lab_corridor', 6, m, 'wander', 4.0, '') for m in (1, 2, 3)],
        range(2) if quick else range(10),
    )


def fig12_runs(quick: bool, output: pathlib.Path) -> list:
    return missions(
        'fig12',
        [('lab_empty', n, 1, 'wander', 4.0, '') for n in (4, 5, 6, 7, 8)],
        range(2) if quick else range(10),
    )


def _team_section(rows, figures: pathlib.Path, by: str, label: str, claim: str, name: str) -> str:
    rows = ran(rows)
    values = sorted({r[by] for r in rows})
    lines = [
        f"| {label} | missions done | P_max: mean of the missions' means [95 %] | "
        'median of samples | largest | unsafe steps |',
        '|---:|---|---|---:|---:|---:|',
    ]
    means = []
    for v in values:
        group = [r for r in rows if r[by] == v]
        samples = np.concatenate([r['p_max'] for r in group])
        mission_means = [np.mean(r['p_max']) for r in group]
        means.append(np.mean(mission_means))
        lines.append(
            f'| {v} | {done_text(group)} | {mean_text(mission_means)} | '
            f'{np.median(samples):.3f} | {samples.max():.3f} | {unsafe_text(group)} |'
        )
    rising = all(b > a for a, b in zip(means, means[1:]))
    fig, (trace, box) = plt.subplots(1, 2, figsize=(11, 4))
    for v in values:
        first = min((r for r in rows if r[by] == v), key=lambda r: r['seed'])
        trace.plot(first['p_max_t'], first['p_max'], lw=0.8, label=f'{v} {label}')
    trace.set_xlabel('simulated time [s]')
    trace.set_ylabel('P_max')
    trace.set_title('one mission each (the lowest seed)')
    trace.legend()
    box.boxplot(
        [np.concatenate([r['p_max'] for r in rows if r[by] == v]) for v in values],
        flierprops={'ms': 2},
    )
    box.set_xticks(range(1, len(values) + 1), [str(v) for v in values])
    box.set_xlabel(label)
    box.set_title('5 Hz samples, all seeds')
    fig.tight_layout()
    fig.savefig(figures / f'{name}.png', dpi=110)
    plt.close(fig)
    verdict = 'holds' if rising else 'does not hold'
    return '\n'.join(
        [
            f"The paper's finding, {claim}, {verdict} here (means "
            f"{', '.join(f'{m:.3f}' for m in means)}).",
            '',
            *lines,
            '',
            f'![{name}]({name}.png)',
        ]
    )


def fig11_section(rows, figures):
    return _team_section(
        rows,
        figures,
        'sheep',
        'sheep',
        'P_max rises with the number of sheep',
        'fig11_p_max_by_sheep',
    )


def fig12_section(rows, figures):
    return _team_section(
        rows,
        figures,
        'herders',
        'herders',
        'P_max rises with the number of herders',
        'fig12_p_max_by_herders',
    )


# ---------------------------------------------------------------------------------- Figs. 13-14

DEFORMED = 0.9  # the team counts as deformed below this share of its starting width


FIG13_CELL = ('lab_narrow_passage', 4, 1, 'wander', 4.0, '')


def fig13_runs(quick: bool, output: pathlib.Path) -> list:
    return missions('fig13_14', [FIG13_CELL], range(1) if quick else range(5))


def fig13_closed_loop_runs(quick: bool, output: pathlib.Path) -> list:
    return missions('fig13_14_closed_loop', [FIG13_CELL], range(1) if quick else range(5), output)


def fig13_section(rows, figures: pathlib.Path) -> str:
    return _fig13(rows, figures, 'fig14_p_max_during_deformation')


def fig13_closed_loop_section(rows, figures: pathlib.Path) -> str:
    return _fig13(rows, figures, 'fig14_closed_loop_p_max_during_deformation')


def _fig13(rows, figures: pathlib.Path, name: str) -> str:
    rows = sorted(ran(rows), key=lambda r: r['seed'])
    lines = [
        '| seed | done | narrowest team [m] (start) | P_max mean, team normal | P_max mean, '
        'deformed | largest, normal | largest, deformed |',
        '|---:|---|---|---:|---:|---:|---:|',
    ]
    higher = 0
    for r in rows:
        width, p = np.asarray(r['team_width']), np.asarray(r['p_max'])
        deformed = width < DEFORMED * width[0]
        normal_mean = p[~deformed].mean() if (~deformed).any() else np.nan
        deformed_mean = p[deformed].mean() if deformed.any() else np.nan
        higher += bool(deformed_mean > normal_mean)
        lines.append(
            f'| {r["seed"]} | {"yes" if r["success"] else "no"} | {width.min():.2f} '
            f'({width[0]:.2f}) | '
            f'{normal_mean:.3f} | {deformed_mean:.3f} | {p[~deformed].max(initial=0):.3f} | '
            f'{p[deformed].max(initial=0):.3f} |'
        )
    if rows:
        r = rows[0]
        fig, axis = plt.subplots(figsize=(9, 3.5))
        axis.plot(r['p_max_t'], r['p_max'], lw=0.8, color='C0')
        axis.set_xlabel('simulated time [s]')
        axis.set_ylabel('P_max', color='C0')
        other = axis.twinx()
        other.plot(r['p_max_t'], r['team_width'], lw=1.0, color='C1')
        other.set_ylabel('team width [m]', color='C1')
        axis.set_title(
            f'4 herders, 1 sheep through lab_narrow_passage (seed {r["seed"]}; paper Figs. 13-14)'
        )
        fig.tight_layout()
        fig.savefig(figures / f'{name}.png', dpi=110)
        plt.close(fig)
    return '\n'.join(
        [
            f'The team counts as deformed while its width is below {DEFORMED:g} of its starting '
            'width. '
            f"The paper's finding, P_max higher while the team is deformed, holds in {higher} of "
            f'{len(rows)} missions here.',
            '',
            *lines,
            '',
            f'![Fig. 14]({name}.png)',
        ]
    )


# ---------------------------------------------------------------------------------- Fig. 15

FIG15_CASES = (('lab_narrow_passage', 7, 2, '3:60'), ('lab_small', 5, 1, '2:15'))
SPIKE_WINDOW = 10.0  # [s] after the failure


def fig15_runs(quick: bool, output: pathlib.Path) -> list:
    return missions(
        'fig15',
        [(m, n, s, 'wander', 1.0, fail) for m, n, s, fail in FIG15_CASES],
        range(1) if quick else range(5),
    )


def fig15_closed_loop_runs(quick: bool, output: pathlib.Path) -> list:
    cases = FIG15_CASES[1:] if quick else FIG15_CASES
    return missions(
        'fig15_closed_loop',
        [(m, n, s, 'wander', 1.0, fail) for m, n, s, fail in cases],
        range(1) if quick else range(5),
        output,
    )


def fig15_section(rows, figures: pathlib.Path) -> str:
    return _fig15(rows, figures, 'fig15_p_max_and_failure')


def fig15_closed_loop_section(rows, figures: pathlib.Path) -> str:
    return _fig15(rows, figures, 'fig15_closed_loop_p_max_and_failure')


def _mean_or(samples: np.ndarray, none: str) -> str:
    return f'{samples.mean():.3f}' if len(samples) else none


def _fig15(rows, figures: pathlib.Path, name: str) -> str:
    rows = sorted(ran(rows), key=lambda r: (r['herders'], r['seed']))
    lines = [
        '| case | seed | done | P_max mean before the failure | largest in the 10 s after it | '
        'mean after those 10 s |',
        '|---|---:|---|---:|---:|---:|',
    ]
    fig, axes = plt.subplots(
        1, len(FIG15_CASES), figsize=(6 * len(FIG15_CASES), 3.5), squeeze=False
    )
    for axis, (herding_map, n, m, fail) in zip(axes[0], FIG15_CASES):
        at = float(fail.split(':')[1])
        group = [r for r in rows if r['map'] == herding_map and r['herders'] == n]
        for r in group:
            t, p = np.asarray(r['p_max_t']), np.asarray(r['p_max'])
            before, spike, after = (
                p[t < at],
                p[(t >= at) & (t < at + SPIKE_WINDOW)],
                p[t >= at + SPIKE_WINDOW],
            )
            lines.append(
                f'| {n} herders, {m} sheep, {herding_map}, herder '
                f'{fail.replace(":", " fails at ")} s | '
                f'{r["seed"]} | {"yes" if r["success"] else "no"} | '
                f'{_mean_or(before, "-")} | {spike.max(initial=0):.3f} | '
                f'{_mean_or(after, "- (the mission ended)")} |'
            )
        if group:
            axis.plot(group[0]['p_max_t'], group[0]['p_max'], lw=0.8)
            axis.axvline(at, color='k', ls='--', lw=0.8)
            axis.set_title(f'{n} herders, {m} sheep, {herding_map} (seed {group[0]["seed"]})')
            axis.set_xlabel('simulated time [s]')
    axes[0][0].set_ylabel('P_max')
    fig.tight_layout()
    fig.savefig(figures / f'{name}.png', dpi=110)
    plt.close(fig)
    return '\n'.join(
        [
            'The dashed line marks the failure. The paper: P_max similar before and after the '
            're-formation, with a short rise while the team is one herder short.',
            '',
            *lines,
            '',
            f'![Fig. 15]({name}.png)',
        ]
    )


# ---------------------------------------------------------------------------------- Table 1

TABLE1_CHUNK = 50  # placements per run


def table1_chunk(ratio: float, sheep: int, chunk: int, placements: int) -> dict:
    """
    Return the fewest herders for ``placements`` random placements (None: no cage), chunk -1.

    The fixed layout.
    """
    if chunk < 0:
        sizes = [fewest(sheep_layout(sheep), ratio)]
    else:
        rng = np.random.default_rng([int(ratio * 100), sheep, chunk])
        sizes = [fewest(random_sheep(sheep, rng), ratio) for _ in range(placements)]
    return {
        'study': 'table1',
        'ratio': ratio,
        'sheep': sheep,
        'chunk': chunk,
        'sizes': sizes,
        'error': '',
    }


def table1_runs(quick: bool, output: pathlib.Path) -> list:
    placements = 20 if quick else 1000
    out = []
    for ratio, sheep in itertools.product(TABLE1_PAPER, (1, 2, 3)):
        chunks = [(-1, 1)] + [
            (c, min(TABLE1_CHUNK, placements - c * TABLE1_CHUNK))
            for c in range(-(-placements // TABLE1_CHUNK))
        ]
        for chunk, count in chunks:
            out.append(
                (('table1', ratio, sheep, chunk), table1_chunk, (ratio, sheep, chunk, count))
            )
    return out


def table1_key(row):
    return ('table1', row['ratio'], row['sheep'], row['chunk'])


def table1_text(row) -> str:
    return (
        f'table1: v_s/v_r {row["ratio"]}, {row["sheep"]} sheep, chunk {row["chunk"]}: '
        f'{len(row["sizes"])} done'
    )


def table1_section(rows, figures: pathlib.Path) -> str:
    lines = [
        '| v_s/v_r | sheep | paper (fixed) | ours (fixed layout) | random placements | fewest / '
        'median / most | needing more than the paper | no cage |',
        '|---:|---:|---:|---:|---:|---|---:|---:|',
    ]
    fig, axes = plt.subplots(len(TABLE1_PAPER), 3, figsize=(10, 7), sharex=True, squeeze=False)
    for i, (ratio, paper) in enumerate(TABLE1_PAPER.items()):
        for j, sheep in enumerate((1, 2, 3)):
            fixed = [
                r['sizes'][0]
                for r in rows
                if r['ratio'] == ratio and r['sheep'] == sheep and r['chunk'] < 0
            ]
            sizes = [
                s
                for r in rows
                if r['ratio'] == ratio and r['sheep'] == sheep and r['chunk'] >= 0
                for s in r['sizes']
            ]
            caged = np.array([s for s in sizes if s is not None])
            spread = f'{caged.min()} / {np.median(caged):g} / {caged.max()}' if len(caged) else '-'
            more = np.count_nonzero(caged > paper[j]) if len(caged) else 0
            lines.append(
                f'| {ratio:.2f} | {sheep} | {paper[j]} | '
                f'{fixed[0] if fixed and fixed[0] else "-"} | '
                f'{len(sizes)} | {spread} | {100 * more / max(1, len(sizes)):.1f} % | '
                f'{100 * (len(sizes) - len(caged)) / max(1, len(sizes)):.1f} % |'
            )
            axis = axes[i][j]
            if len(caged):
                axis.hist(caged, bins=np.arange(2.5, 9.5), rwidth=0.8)
            axis.axvline(paper[j], color='k', ls='--', lw=0.8)
            axis.set_title(f'v_s/v_r {ratio:.2f}, {sheep} sheep', fontsize=9)
    for axis in axes[-1]:
        axis.set_xlabel('fewest herders')
    fig.suptitle(
        "Fewest herders over random sheep placements (dashed: the paper's fixed placement)"
    )
    fig.tight_layout()
    fig.savefig(figures / 'table1_fewest_herders.png', dpi=110)
    plt.close(fig)
    return '\n'.join(
        [
            '8 standby herders on the 8 m x 5 m field of benchmarks/lab_field.py, Algorithm 2, '
            'sheep '
            "placed uniformly within 0.4 m of the field's centre.",
            '',
            *lines,
            '',
            '![Table 1 and Fig. 8](table1_fewest_herders.png)',
        ]
    )


# ---------------------------------------------------------------------------------- Tables 2-3


def _tables_args(quick: bool, sheep: int):
    if sheep == 1:
        size = (
            [
                '--starts',
                '2',
                '--runs',
                '1',
                '--baseline-starts',
                '1',
                '--max-nodes',
                '20000',
                '--baseline-nodes',
                '2000',
            ]
            if quick
            else ['--full']
        )
    else:  # Table 2 with more sheep: the guided planner alone, 20 starts x 10 runs
        size = ['--starts', '1', '--runs', '1'] if quick else ['--starts', '20', '--runs', '10']
        size += ['--tables', '2', '--variants', 'guided'] + (
            ['--max-nodes', '20000'] if quick else []
        )
    return rrt_tables.parse_args(size + ['--sheep', str(sheep)])


def tables_runs(quick: bool, output: pathlib.Path) -> list:
    return [run for sheep in (1, 2, 3) for run in rrt_tables.runs(_tables_args(quick, sheep))]


def tables_section(rows, figures) -> str:
    return '\n'.join(rrt_tables.report(rows, sheep) for sheep in (1, 2, 3))


def tables_size(quick: bool) -> str:
    if quick:
        return (
            '1 sheep: 2 starts x 1 guided run per cell on 20,000 nodes, baselines on 1 start (b '
            'on 2,000 nodes); Table 2 with 2 and 3 sheep: 1 start x 1 run'
        )
    return (
        '1 sheep: 20 starts x 50 guided runs per cell on 200,000 nodes, baselines (a) and (b) on '
        'the same 20 '
        'starts x 1 run ((a) 200,000 nodes, (b) 20,000); Table 2 with 2 and 3 sheep: 20 starts x '
        '10 guided runs'
    )


def _missions_size(runs: Callable[[bool, pathlib.Path], list]) -> Callable[[bool], str]:
    def size(quick: bool) -> str:
        todo = runs(quick, pathlib.Path('.'))
        seeds = sorted({arguments[6] for _, _, arguments in todo})
        if todo and todo[0][1] is closed_loop_mission:
            kind = (
                'closed-loop missions (the demo over DDS, '
                "the simulation's 100,000 nodes per attempt)"
            )
        else:
            kind = f'offline missions, {OFFLINE_NODES:,} nodes per planning attempt'
        return f'{len(todo)} {kind}, sheep seeds {seeds[0]}-{seeds[-1]}, planner seed 0'

    return size


STUDIES = {
    s.name: s
    for s in [
        Study(
            'tables',
            "Tables 2 and 3: the RRT caging planner on the paper's environments",
            tables_runs,
            tables_section,
            rrt_tables.key_of,
            rrt_tables.describe,
            tables_size,
        ),
        Study(
            'table1',
            'Table 1 and Fig. 8: the fewest herders for an initial cage',
            table1_runs,
            table1_section,
            table1_key,
            table1_text,
            lambda quick: (
                f'{20 if quick else 1000} random placements per cell and the fixed layout'
            ),
        ),
        Study(
            'fig9',
            'Fig. 9: P_max by sheep mode and t_R/t_H',
            fig9_runs,
            fig9_section,
            mission_key,
            mission_text,
            _missions_size(fig9_runs),
        ),
        Study(
            'fig11',
            'Fig. 11: P_max with 1, 2 and 3 sheep (6 herders)',
            fig11_runs,
            fig11_section,
            mission_key,
            mission_text,
            _missions_size(fig11_runs),
        ),
        Study(
            'fig12',
            'Fig. 12: P_max with 4 to 8 herders (1 sheep)',
            fig12_runs,
            fig12_section,
            mission_key,
            mission_text,
            _missions_size(fig12_runs),
        ),
        Study(
            'fig13_14',
            'Figs. 13-14: the team deforms through a narrow passage',
            fig13_runs,
            fig13_section,
            mission_key,
            mission_text,
            _missions_size(fig13_runs),
        ),
        Study(
            'fig15',
            'Fig. 15: P_max before and after a herder fails',
            fig15_runs,
            fig15_section,
            mission_key,
            mission_text,
            _missions_size(fig15_runs),
        ),
        Study(
            'fig9_closed_loop',
            'Fig. 9 in the closed loop',
            fig9_closed_loop_runs,
            fig9_closed_loop_section,
            mission_key,
            mission_text,
            _missions_size(fig9_closed_loop_runs),
            cores_per_run=2,
        ),
        Study(
            'fig13_14_closed_loop',
            'Figs. 13-14 in the closed loop',
            fig13_closed_loop_runs,
            fig13_closed_loop_section,
            mission_key,
            mission_text,
            _missions_size(fig13_closed_loop_runs),
            cores_per_run=2,
        ),
        Study(
            'fig15_closed_loop',
            'Fig. 15 in the closed loop',
            fig15_closed_loop_runs,
            fig15_closed_loop_section,
            mission_key,
            mission_text,
            _missions_size(fig15_closed_loop_runs),
            cores_per_run=2,
        ),
    ]
}
