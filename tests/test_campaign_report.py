"""
The campaigns' bookkeeping.

The no-escape campaign (benchmarks/no_escape_campaign.py): a mission's row comes from its log, an
escape is found by the caging core and reported by seed with the command that replays it, and a
campaign with one fails; its missions are the demo's, here their output folders are written by
hand, and the "demo" is /bin/true. The offline campaign (benchmarks/offline_campaign.py) runs real
offline missions through a local Dask cluster and resumes where it stopped.
"""

import json
import pathlib
import sys
import types

from herding_planner.planning.planning_log import read
import numpy as np
import pytest

BENCHMARKS = pathlib.Path(__file__).resolve().parents[1] / 'benchmarks'
sys.path.insert(0, str(BENCHMARKS))  # the campaigns import their siblings, as when run from there
import no_escape_campaign as campaign  # noqa: E402, I100
import offline_campaign  # noqa: E402
import offline_mission  # noqa: E402

RING = [
    [1.5 + 0.6 * np.cos(a), 1.5 + 0.6 * np.sin(a)]
    for a in np.linspace(0, 2 * np.pi, 6, endpoint=False)
]


def _mission(folder: pathlib.Path, sheep_track, success=True):
    folder.mkdir(parents=True)
    lines = [
        {
            'type': 'meta',
            't': 0.0,
            'map': 'lab_small',
            'herders': [f'herder_{i}' for i in range(6)],
            'sheep': ['sheep_0'],
        }
    ]
    lines += [
        {
            'type': 'poses',
            't': 0.1 * k,
            'herders': [list(map(float, p)) for p in RING],
            'sheep': [s],
        }
        for k, s in enumerate(sheep_track)
    ]
    lines += [
        {
            'type': 'cage',
            't': 0.1 * k,
            'all_caged': True,
            'min_margin': 0.2,
            'p_max': 0.3 + 0.01 * k,
            'sheep': [],
        }
        for k in range(len(sheep_track))
    ]
    (folder / 'mission.jsonl').write_text(''.join(json.dumps(line) + '\n' for line in lines))
    (folder / 'summary.json').write_text(
        json.dumps({'success': success, 'replans': 2, 'reason': 'x'})
    )


def _args(tmp_path):
    return {'output': tmp_path, 'herders': 6, 'time_limit': 900.0, 'fail_herder': ''}


def _row(tmp_path, track, seed, success=True):
    folder = tmp_path / f'lab_small-1sheep-wander-ratio1-seed{seed}'
    _mission(folder, track, success)
    return campaign.run_one(_args(tmp_path), '/bin/true', 'lab_small', 1, 'wander', 1.0, seed)


def test_an_escape_is_counted_from_the_log_and_reported_with_its_replay(tmp_path, capsys):
    stays = _row(tmp_path, [[1.5, 1.5]] * 5, seed=0)
    leaves = _row(tmp_path, [[1.5, 1.5], [1.5, 1.6], [3.0, 1.5]], seed=1, success=False)
    assert stays['escapes'] == 0 and stays['caged'] and stays['success'] and stays['replans'] == 2
    assert leaves['escapes'] == 1 and not leaves['success']
    assert leaves['p_max'] == [0.3, 0.31, 0.32]
    assert '--seed 1' in leaves['replay'] and leaves['replay'].startswith('scripts/run_demo.sh')

    assert campaign.report([stays, leaves], tmp_path) == 1  # an escape fails the campaign
    out = capsys.readouterr().out
    assert 'ESCAPE: seed 1' in out and 'ESCAPE: seed 0' not in out
    assert 'missions completed: 1 of 2; runs with an escape: 1' in out
    cell = next(line for line in out.splitlines() if line.startswith('lab_small'))
    assert cell.split()[4:7] == ['2', '1', '1']  # runs, done, escapes (seeds pooled)
    assert (tmp_path / 'p_max_by_mode_and_ratio.png').stat().st_size > 0


def test_a_mission_without_a_log_is_reported_and_run_again_on_resume(tmp_path, capsys):
    row = campaign.run_one(_args(tmp_path), '/bin/true', 'lab_small', 2, 'escape', 4.0, 3)
    assert row['error'].startswith('no summary or log')
    assert campaign.cell_of(row) is None  # --resume does not count it as done
    assert campaign.report([row], tmp_path) == 1
    assert 'NO LOG:' in capsys.readouterr().out


def test_a_mission_stopped_by_a_signal_is_no_result_and_runs_again_on_resume(tmp_path):
    folder = tmp_path / 'lab_small-1sheep-wander-ratio2-seed0'
    _mission(folder, [[1.5, 1.5]] * 3, success=False)
    summary = {'success': False, 'reason': 'stopped by SIGINT', 'stopped_by_signal': 2}
    (folder / 'summary.json').write_text(json.dumps(summary))
    row = campaign.run_one(_args(tmp_path), '/bin/true', 'lab_small', 1, 'wander', 2.0, 0)
    assert row['escapes'] == 0 and not row['success']  # what it did is kept for a look
    assert row['error'].startswith('the demo was stopped by a signal (stopped by SIGINT)')
    assert campaign.cell_of(row) is None


def test_a_mission_gets_more_time_at_a_longer_repulsion():
    args = types.SimpleNamespace(herders=6, time_limit=900.0, fail_herder='')
    command = campaign.demo_command(args, 'lab_clutter', 2, 'escape', 8.0, 4, 'out')
    assert command[command.index('--time-limit') + 1] == '4050'  # 900 * (1 + 8) / 2
    assert command[command.index('--ratio') + 1] == '8' and '--quiet' in command
    assert '--fail-herder' not in command


def test_a_campaign_with_a_herder_failure_asks_every_demo_for_it():
    args = types.SimpleNamespace(herders=7, time_limit=900.0, fail_herder='herder_3:60')
    command = campaign.demo_command(args, 'lab_narrow_passage', 2, 'wander', 1.0, 0, 'out')
    assert command[command.index('--fail-herder') + 1] == 'herder_3:60'
    assert command[command.index('--herders') + 1] == '7'
    assert '--planner-seed' not in command


def test_a_campaign_may_plan_every_mission_with_one_planner_seed():
    args = types.SimpleNamespace(herders=4, time_limit=900.0, fail_herder='', planner_seed=0)
    command = campaign.demo_command(args, 'lab_small', 1, 'escape', 2.0, 3, 'out')
    assert (
        command[command.index('--planner-seed') + 1] == '0'
        and command[command.index('--seed') + 1] == '3'
    )


def test_the_offline_campaign_runs_on_a_local_cluster_and_resumes_where_it_stopped(
    tmp_path, capsys
):
    cells = [
        '--maps',
        'lab_small',
        '--sheep',
        '1',
        '--modes',
        'wander',
        'escape',
        '--ratios',
        '1',
        '--herders',
        '4',
        '--output',
        str(tmp_path),
        '--workers',
        '2',
    ]
    assert offline_campaign.main([*cells, '--seeds', '0']) == 0
    rows = json.loads((tmp_path / 'campaign.json').read_text())
    assert sorted(r['mode'] for r in rows) == ['escape', 'wander']
    assert all(
        r['success'] and r['uncaged'] == 0 and r['steps'] > 0 and not r['error'] for r in rows
    )
    first = capsys.readouterr().out
    assert '2 missions (0 already done); 2 local workers' in first
    # Started again with one more seed: only the two new missions run.
    assert offline_campaign.main([*cells, '--seeds', '0', '1', '--resume']) == 0
    out = capsys.readouterr().out
    assert '4 missions (2 already done)' in out and out.count('] lab_small 1 sheep') == 2
    rows = json.loads((tmp_path / 'campaign.json').read_text())
    assert sorted((r['mode'], r['seed']) for r in rows) == [
        ('escape', 0),
        ('escape', 1),
        ('wander', 0),
        ('wander', 1),
    ]
    assert 'missions completed: 4 of 4 (100.0 %)' in out
    # The same cell and seed, the same mission: a node budget, not a clock, ends each attempt.
    again = offline_campaign.mission('lab_small', 1, 'wander', 1.0, 0, 4, 900.0, 20000)
    first_row = next(r for r in rows if (r['mode'], r['seed']) == ('wander', 0))
    assert (again['steps'], again['simulated'], again['replans']) == (
        first_row['steps'],
        first_row['simulated'],
        first_row['replans'],
    )


def test_a_planner_parameter_given_as_name_value_reaches_every_planning_attempt(tmp_path, capsys):
    args = offline_campaign.parse_args(['--param', 'sheep_spacing:=0.4', '--param', 'seed:=3'])
    assert args.parameters == [('sheep_spacing', 0.4), ('seed', 3)]
    for bad in ('no_such_parameter:=1', 'sheep_spacing=0.4', 'horizon_replans:=two'):
        with pytest.raises(SystemExit):
            offline_campaign.parse_args(['--param', bad])
        err = capsys.readouterr().err
        assert 'NAME:=VALUE' in err or 'is not of type int' in err, err
    log = tmp_path / 'planning.jsonl'
    short_offline_mission(planning_log=str(log), parameters=dict(args.parameters))
    attempts = read(str(log))
    assert attempts and all(a.config.sheep_spacing == 0.4 for a in attempts)


def test_the_phase_log_sets_the_measured_cage_beside_the_plan(tmp_path):
    log = tmp_path / 'phases.jsonl'
    result = short_offline_mission(phase_log=str(log))
    lines = [json.loads(line) for line in log.read_text().splitlines()]
    herding = [line for line in lines if line['phase'] == 'HERDING']
    assert len(herding) == result['steps'] > 0
    assert [line['t'] for line in lines] == sorted(line['t'] for line in lines)
    first = herding[0]
    # The first step starts from the plan's start: the flock the plan was made for.
    assert first['reached'] == 0 and first['prediction_error'] == 0.0
    assert first['planned_margin'] == pytest.approx(first['measured_margin'], abs=1e-3)
    assert all(0 <= line['reached'] <= line['steps'] for line in herding)
    assert all(line['measured_margin'] > 0 for line in herding)


def short_offline_mission(**options) -> dict:
    """Run 20 simulated seconds of an offline mission, 4 herders and a sheep on lab_small."""
    return offline_mission.run_mission(
        map_spec='lab_small',
        herders=4,
        sheep=1,
        time_limit=20.0,
        max_nodes=20000,
        quiet=True,
        **options,
    )


def _after(seconds: float) -> dict:
    import time

    time.sleep(seconds)
    return {'key': seconds}


def test_sigterm_stops_a_campaign_with_the_finished_rows_written(tmp_path, capsys):
    import os
    import signal

    import campaign_engine

    def describe(row):
        # As a scheduler or `kill` would, once the first mission is in.
        os.kill(os.getpid(), signal.SIGTERM)
        return str(row)

    before = signal.getsignal(signal.SIGTERM)
    results = tmp_path / 'rows.json'
    args = types.SimpleNamespace(resume=False, scheduler=None, workers=1)
    missions = [(0.1, _after, (0.1,)), (120.0, _after, (120.0,))]
    rows = campaign_engine.run_campaign(
        missions, results, args, key_of=lambda r: r['key'], describe=describe
    )
    assert rows == [{'key': 0.1}]
    assert json.loads(results.read_text()) == [{'key': 0.1}]
    assert 'stopped after 1 of 2 missions; --resume goes on from here' in capsys.readouterr().out
    assert signal.getsignal(signal.SIGTERM) == before


def _crash(reason: str) -> dict:
    raise ValueError(reason)


def test_a_mission_that_raises_costs_its_row_not_the_campaign(tmp_path, capsys):
    import campaign_engine

    results = tmp_path / 'rows.json'
    args = types.SimpleNamespace(resume=False, scheduler=None, workers=1)
    missions = [('bad', _crash, ('no start',)), (0.1, _after, (0.1,))]
    rows = campaign_engine.run_campaign(
        missions, results, args, key_of=lambda r: r['key'], describe=str
    )
    assert rows == [{'key': 0.1}] and json.loads(results.read_text()) == rows
    out = capsys.readouterr().out
    assert "mission bad failed, no row: ValueError('no start')" in out
    assert '1 missions failed; --resume runs them again' in out
