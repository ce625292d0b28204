"""
The paper reproduction (benchmarks/reproduce_paper.py).

One real study end to end through a local Dask cluster, resumed; the findings and intervals its
report states, from rows made by hand; and the Tables 2-3 report with both baselines.
"""

import gzip
import json
import pathlib
import sys

import numpy as np

BENCHMARKS = pathlib.Path(__file__).resolve().parents[1] / 'benchmarks'
sys.path.insert(0, str(BENCHMARKS))  # the studies import their siblings, as when run from there
from intervals import bootstrap_interval  # noqa: E402, I100
import paper_studies  # noqa: E402
import reproduce_paper  # noqa: E402
import rrt_tables  # noqa: E402


def test_the_deformation_study_runs_a_real_mission_writes_its_report_and_resumes(tmp_path, capsys):
    argv = ['--quick', '--only', 'fig13_14', '--output', str(tmp_path), '--workers', '1']
    assert reproduce_paper.main(argv) == 0
    report = (tmp_path / 'quick' / 'quick-report' / 'README.md').read_text()
    assert '## Figs. 13-14' in report and '(quick version)' in report
    assert (
        '- **Commit:** ' in report and '- **Machine:** ' in report and '--only fig13_14' in report
    )
    assert 'Not run yet: Tables 2 and 3' in report
    rows = json.loads((tmp_path / 'quick' / 'fig13_14.json').read_text())
    assert len(rows) == 1 and rows[0]['success'] and rows[0]['uncaged'] == 0
    # 5 Hz samples of P_max and of the team's width over the whole mission.
    assert len(rows[0]['p_max']) == len(rows[0]['team_width']) >= 5 * rows[0]['simulated'] - 1
    assert (
        min(rows[0]['team_width']) < 0.9 * rows[0]['team_width'][0]
    )  # it deformed for the passage
    assert (
        tmp_path / 'quick' / 'quick-report' / 'fig14_p_max_during_deformation.png'
    ).stat().st_size > 0
    note = json.loads((tmp_path / 'quick' / 'fig13_14.run.json').read_text())
    capsys.readouterr()
    # Resumed with nothing left to run: the report is written again, the run's note stands.
    assert reproduce_paper.main(argv + ['--resume']) == 0
    assert 'every run is in the results already' in capsys.readouterr().out
    assert json.loads((tmp_path / 'quick' / 'fig13_14.json').read_text()) == rows
    assert json.loads((tmp_path / 'quick' / 'fig13_14.run.json').read_text()) == note
    # A lost row is run again on resume, and only that one.
    (tmp_path / 'quick' / 'fig13_14.json').write_text('[]')
    assert reproduce_paper.main(argv + ['--resume']) == 0
    assert '1 missions (0 already done)' in capsys.readouterr().out
    assert (
        json.loads((tmp_path / 'quick' / 'fig13_14.json').read_text())[0]['steps']
        == rows[0]['steps']
    )


def test_a_clone_resumes_from_the_rows_kept_beside_the_report(tmp_path, capsys):
    output, report_dir = tmp_path / 'output', tmp_path / 'report'
    argv = ['--quick', '--only', 'fig13_14', '--output', str(output), '--workers', '1']
    argv += ['--report-dir', str(report_dir)]
    assert reproduce_paper.main(argv) == 0
    rows = json.loads((output / 'quick' / 'fig13_14.json').read_text())
    note = json.loads((output / 'quick' / 'fig13_14.run.json').read_text())
    assert json.loads(gzip.decompress((report_dir / 'data' / 'fig13_14.json.gz').read_bytes()))
    # A section whose rows are on another machine, as an earlier run wrote it.
    table1 = paper_studies.STUDIES['table1'].title
    earlier = [f'## {table1}', '', '- **Commit:** abc1234', '', 'its numbers', '']
    report = report_dir / 'README.md'
    report.write_text(report.read_text() + '\n'.join(earlier))
    # A clean clone: the report and what is kept beside it, no --output.
    for results in (output / 'quick').glob('fig13_14*'):
        results.unlink()
    capsys.readouterr()
    assert reproduce_paper.main(argv + ['--resume']) == 0
    assert 'every run is in the results already' in capsys.readouterr().out
    assert json.loads((output / 'quick' / 'fig13_14.json').read_text()) == rows
    assert json.loads((output / 'quick' / 'fig13_14.run.json').read_text()) == note
    text = report.read_text()
    assert '\n'.join(earlier) in text and '## Figs. 13-14' in text
    assert table1 not in text.split('Not run yet: ')[1].split('\n')[0]
    # Table 1's section sits in the studies' order, before the deformation study's.
    assert text.index(f'## {table1}') < text.index('## Figs. 13-14')


def test_a_closed_loop_row_has_the_true_team_width_at_each_p_max_sample(tmp_path):
    square, strip = [[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 0], [1, 0], [1, 0.5], [0, 0.5]]
    measured = [[0, 0], [3, 0], [3, 3], [0, 3]]  # the mocap's view, not what is judged
    records = [
        {'type': 'meta', 'herders': ['h0', 'h1', 'h2', 'h3'], 'sheep': ['s0']},
        {'type': 'poses', 't': 0.0, 'herders': measured, 'sheep': [[0.5, 0.5]],
         'true_herders': square, 'true_sheep': [[0.5, 0.5]]},
        {'type': 'poses', 't': 1.0, 'herders': measured, 'sheep': [[0.5, 0.25]],
         'true_herders': strip, 'true_sheep': [[0.5, 0.25]]},
    ]
    log = tmp_path / 'mission.jsonl'
    log.write_text(''.join(json.dumps(r) + '\n' for r in records))
    widths = paper_studies.team_widths(log, {'p_max_t': [0.0, 0.5, 1.0, 2.0]})
    assert widths == [1.0, 1.0, 0.5, 0.5]


def _row(herding_map, mode, ratio, seed, p_max):
    return {
        'study': 'fig9',
        'map': herding_map,
        'herders': 4,
        'sheep': 1,
        'mode': mode,
        'ratio': ratio,
        'seed': seed,
        'fail': '',
        'error': '',
        'success': True,
        'uncaged': 0,
        'unsafe_steps': 1,
        'replans': 0,
        'p_max': list(p_max),
        'p_max_t': [0.2 * k for k in range(len(p_max))],
    }


def test_the_fig9_finding_counts_the_cells_where_escape_raises_p_max(tmp_path):
    rows = []
    for seed in range(3):
        rows.append(_row('lab_small', 'wander', 1.0, seed, [0.20, 0.21]))
        rows.append(_row('lab_small', 'escape', 1.0, seed, [0.25, 0.40]))  # higher and wider
        rows.append(_row('lab_empty', 'wander', 1.0, seed, [0.30, 0.31]))
        rows.append(_row('lab_empty', 'escape', 1.0, seed, [0.22, 0.23]))  # lower, as narrow
    text = paper_studies.fig9_section(rows, tmp_path)
    assert 'holds in 1 of 2 (map, t_R/t_H) cells' in text
    assert 'is the wider in 1 of 2' in text
    assert '| lab_small | 1 | escape | 3 of 3 | 0.325 [0.325, 0.325] |' in text
    assert (tmp_path / 'fig9_p_max_by_mode_and_ratio.png').stat().st_size > 0


def test_the_team_size_finding_needs_p_max_to_rise_with_every_step(tmp_path):
    rows = [
        dict(_row('lab_empty', 'wander', 4.0, seed, [p, p]), study='fig12', herders=n)
        for seed in range(2)
        for n, p in ((4, 0.2), (5, 0.3), (6, 0.25))
    ]
    text = paper_studies.fig12_section(rows, tmp_path)
    assert (
        'rises with the number of herders, does not hold here (means 0.200, 0.300, 0.250)' in text
    )


def test_a_failure_case_that_ends_soon_after_the_failure_says_so(tmp_path):
    t = [0.5 * k for k in range(40)]  # 0-19.5 s: lab_small's herder fails at 15 s
    p = [0.2] * 30 + [0.3] * 10
    row = dict(
        _row('lab_small', 'wander', 1.0, 0, p), study='fig15', herders=5, fail='2:15', p_max_t=t
    )
    text = paper_studies.fig15_section([row], tmp_path)
    assert '| 0 | yes | 0.200 | 0.300 | - (the mission ended) |' in text
    assert (tmp_path / 'fig15_p_max_and_failure.png').stat().st_size > 0


def test_a_bootstrap_interval_resamples_whole_units():
    assert bootstrap_interval([0.5]) == (0.5, 0.5)
    low, high = bootstrap_interval([0.0, 1.0] * 10)
    assert 0.2 < low < 0.5 < high < 0.8
    assert bootstrap_interval([0.0, 1.0] * 10) == (low, high)  # seeded: the same every time


def test_the_tables_report_both_baselines_and_the_proposition_2_breaks_of_b():
    def run(variant, start, success, **extra):
        return {
            'table': 'Table 2',
            'cell': 'gap/d 1.0',
            'variant': variant,
            'herders': 4,
            'sheep': 1,
            'start': start,
            'run': 0,
            'success': success,
            'seconds': 2.0,
            'nodes': 10,
            'reason': '',
            'steps': 5,
            **extra,
        }

    rows = (
        [run('guided', s, True) for s in range(4)]
        + [run('paper', s, False) for s in range(4)]
        + [run('authors_code', s, s < 2, breaking_steps=3 if s < 2 else 0) for s in range(4)]
    )
    text = rrt_tables.report(rows, sheep=1)
    line = next(t for t in text.splitlines() if t.startswith('| gap/d 1.0 | 4 |'))
    cells = [c.strip() for c in line.split('|')[1:-1]]
    assert cells[2] == '2.00 s, 100 % [100, 100]'
    assert cells[3] == '-, 0 % [0, 0]'
    assert cells[4].startswith('2.00 s, 50 % [')
    assert cells[5] == '6 of 10 steps; 2 of 2 paths'
    assert cells[6] == '1.7 s, 96 %'
    assert np.isfinite(float(cells[4].split('[')[1].split(',')[0]))
    pooled = next(t for t in text.splitlines() if t.startswith('Pooled over the cells: '))
    assert pooled.startswith(
        'Pooled over the cells: ours (guided) 4 of 4 runs (100 %), (a) Algorithm 4 0 of 4 runs '
        "(0 %), (b) authors' code's rule 2 of 4 runs (50 %); the paper, "
    )
    assert pooled.endswith(
        'of the paths of (b), 2 of 2 have a step that breaks Proposition 2 (6 of 10 steps).'
    )


def test_a_start_seed_without_a_formation_is_followed_by_derived_seeds(monkeypatch):
    draws = []

    def random_start(herding_map, n, sheep_count, rng):
        draws.append(rng.uniform())
        if len(draws) < 3:
            raise RuntimeError('no caging start formation')
        return np.zeros((n, 2)), np.zeros((sheep_count, 2))

    monkeypatch.setattr(rrt_tables, 'random_start', random_start)
    monkeypatch.setattr(rrt_tables, '_map', lambda env_file, goal: None)
    rrt_tables._start.cache_clear()
    herders, sheep = rrt_tables._start('env.json', (0, 0, 1, 1), 4, 1, 12345)
    assert herders.shape == (4, 2) and sheep.shape == (1, 2)
    assert draws == [
        np.random.default_rng(12345).uniform(),
        np.random.default_rng((12345, 1)).uniform(),
        np.random.default_rng((12345, 2)).uniform(),
    ]
    rrt_tables._start.cache_clear()
