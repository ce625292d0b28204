"""benchmarks/phase_log_summary.py: hull areas of a phase log, and what changed them."""

import json
import math
import pathlib
import sys

import numpy as np
import pytest

BENCHMARKS = pathlib.Path(__file__).resolve().parents[1] / 'benchmarks'
sys.path.insert(0, str(BENCHMARKS))
import phase_log_summary  # noqa: E402, I100


def hexagon(side: float, centre=(0.0, 0.0)) -> list:
    angles = np.arange(6) * math.pi / 3
    return (np.asarray(centre) + side * np.c_[np.cos(angles), np.sin(angles)]).tolist()


def test_a_regular_hexagon_has_its_area_and_collinear_herders_none():
    assert phase_log_summary.hull_area(hexagon(0.5)) == pytest.approx(1.5 * math.sqrt(3) * 0.25)
    assert phase_log_summary.hull_area([[0, 0], [1, 0], [2, 0]]) == 0.0


def test_the_area_each_kind_of_phase_added_is_summed(tmp_path, capsys):
    sheep = [[0.0, 0.1], [0.0, -0.1]]
    rows = [
        {'t': 0.0, 'reason': 'step 1/3', 'herders': hexagon(0.75), 'sheep': sheep},
        {'t': 0.5, 'reason': 'widening the cage (margin 0.04 m)', 'herders': hexagon(0.6),
         'sheep': sheep},
        {'t': 1.0, 'reason': 'step 2/3', 'herders': hexagon(0.55), 'sheep': sheep},
        {'t': 1.5, 'reason': 'repulsion', 'herders': hexagon(0.5), 'sheep': sheep},
    ]
    log = tmp_path / 'phases.jsonl'
    log.write_text(''.join(json.dumps(r) + '\n' for r in rows))
    assert phase_log_summary.main([str(log), '--every', '1']) == 0
    out = capsys.readouterr().out
    area = phase_log_summary.hull_area
    steps = area(hexagon(0.6)) - area(hexagon(0.75)) + area(hexagon(0.5)) - area(hexagon(0.55))
    widening = area(hexagon(0.55)) - area(hexagon(0.6))
    assert f'- path steps: {steps:+.3f} m^2' in out
    assert f'- widening moves: {widening:+.3f} m^2' in out
    timeline = out.split('\n\n')[0]  # the first table; the final state's follows
    times = [line.split(' | ')[0] for line in timeline.splitlines() if line.startswith('| ')]
    assert times == ['| t [s]', '| 0.0', '| 1.0']


def test_the_margin_each_kind_of_phase_took_is_summed_repulsion_apart(tmp_path, capsys):
    herders, sheep = hexagon(0.6), [[0.0, 0.0]]
    phases = [
        ('HERDING', 'step 1/2', 0.060),
        ('REPULSION', 'repulsion', 0.050),
        ('HERDING', 'step 2/2', 0.055),
        ('REPULSION', 'repulsion', 0.045),
        ('HERDING', 'widening the cage (margin 0.048 m)', 0.048),
        ('REPULSION', 'repulsion', 0.050),
    ]
    rows = [
        {'t': 0.1 * k, 'phase': phase, 'reason': reason, 'measured_margin': margin,
         'herders': herders, 'sheep': sheep}
        for k, (phase, reason, margin) in enumerate(phases)
    ]
    log = tmp_path / 'phases.jsonl'
    log.write_text(''.join(json.dumps(r) + '\n' for r in rows))
    assert phase_log_summary.main([str(log)]) == 0
    out = capsys.readouterr().out
    # Steps took 10 and 10 mm; repulsion gave back 5 and 3 mm; the widening move 2 mm.
    assert '- path steps: -0.020 m in 2 phases (-10.0 mm each)' in out
    assert '- repulsion phases: +0.008 m in 2 phases (+4.0 mm each)' in out
    assert '- widening moves: +0.002 m in 1 phases (+2.0 mm each)' in out


def test_the_final_state_names_each_sheeps_chain_and_the_cells_it_splits_into():
    # Two rows of three herders 0.64 m apart: the middle pair fences the two sheep apart.
    grid = [[0.0, 0.0], [0.65, 0.0], [1.3, 0.0], [1.3, 0.64], [0.65, 0.64], [0.0, 0.64]]
    split = phase_log_summary.final_state({'t': 2.0, 'herders': grid,
                                           'sheep': [[0.32, 0.32], [0.98, 0.32]]})
    assert split[0] == 'the state at t = 2.00 s, sheep by sheep:'
    assert '| 0 | yes | 0-1-4-5 |' in split[4] and '| 1 | yes | 1-2-3-4 |' in split[5]
    assert split[-1] == 'the chains hold the flock in 2 cell(s)'
    ring = phase_log_summary.final_state({'t': 0.0, 'herders': hexagon(0.6),
                                          'sheep': [[-0.1, 0.0], [0.1, 0.0]]})
    assert ring[-1] == 'the chains hold the flock in 1 cell(s)'
    assert ring[4].startswith('| 0 | yes | 0-1-2-3-4-5 | 0.300 |')
