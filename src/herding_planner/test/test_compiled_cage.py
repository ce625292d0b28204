"""
The compiled cage verification against gudhi's, on 100,000 random and adversarial cases.

Kinds of configuration (n from 3 to 16 herders, m from 1 to 10 sheep):
random points; rings of herders about their flock (mostly cages); points snapped to a
coarse grid (cocircular, collinear and coincident herders: the Delaunay triangulation
is not unique); duplicated herders; herders on a rounded line with a few off it (nearly
collinear); sheep on chain segments and on herders. The comparison rules are
``cage_comparison.differences``.
"""

import multiprocessing

from herding_planner.caging import compiled_cage
from herding_planner.caging.cage_comparison import differences
from herding_planner.caging.cage_verification import verify_cage, verify_cage_reference
import numpy as np
import pytest

CASES = 100_000
KINDS = ('random', 'ring', 'grid', 'duplicates', 'near_collinear', 'on_segments')
UNIQUE = {
    'random': True,
    'ring': True,
    'grid': False,
    'duplicates': True,
    'near_collinear': False,
    'on_segments': False,
}


def configuration(kind: str, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    n, m = int(rng.integers(3, 17)), int(rng.integers(1, 11))
    herders, sheep = rng.random((n, 2)), rng.random((m, 2))
    if kind == 'ring':
        angles = (np.arange(n) + rng.uniform(-0.4, 0.4, n)) * 2 * np.pi / n
        herders = rng.uniform(0.8, 1.2, (n, 1)) * np.c_[np.cos(angles), np.sin(angles)]
        sheep = rng.uniform(-0.6, 0.6, (m, 2))
    elif kind == 'grid':
        herders, sheep = np.round(herders * 4) / 4, np.round(sheep * 8) / 8
    elif kind == 'duplicates':
        herders[rng.integers(0, n, n // 3)] = herders[rng.integers(0, n, n // 3)]
    elif kind == 'near_collinear':
        a, b = rng.random(2), rng.random(2)
        on_line = rng.random(n) < 0.7
        herders[on_line] = a + rng.random((int(on_line.sum()), 1)) * (b - a)
    elif kind == 'on_segments':
        i, j = rng.integers(0, n, m), rng.integers(0, n, m)
        t = np.where(rng.random(m) < 0.5, 0.5, rng.random(m))
        sheep = herders[i] + t[:, None] * (herders[j] - herders[i])
        sheep[rng.random(m) < 0.2] = herders[0]
    return herders, sheep


def _compare(task: tuple[int, int]) -> dict:
    seed, count = task
    rng = np.random.default_rng(seed)
    tally = {'compared': 0, 'caged': 0, 'uncaged': 0, 'failures': []}
    tally.update({f'undecided {kind}': 0 for kind in KINDS})
    for case in range(count):
        kind = KINDS[case % len(KINDS)]
        herders, sheep = configuration(kind, rng)
        reference = verify_cage_reference(herders, sheep)
        status, _ = compiled_cage.verify_packed(herders, sheep)
        tally[f'undecided {kind}'] += status == compiled_cage.FAILED
        tally['compared'] += 1
        caged = sum(s.caged for s in reference.sheep)
        tally['caged'] += caged
        tally['uncaged'] += len(sheep) - caged
        # Where the kernel defers, verify_cage is gudhi's path itself: nothing to compare.
        found = (
            []
            if status != compiled_cage.CAGED
            else differences(
                verify_cage(herders, sheep), reference, unique_triangulation=UNIQUE[kind]
            )
        )
        if found and len(tally['failures']) < 5:
            tally['failures'].append((kind, herders.tolist(), sheep.tolist(), found))
    return tally


def test_the_compiled_path_agrees_with_gudhi_on_100000_configurations():
    tasks = [(seed, CASES // 2) for seed in (1, 2)]  # one share per core
    with multiprocessing.get_context('fork').Pool(2) as pool:
        tallies = pool.map(_compare, tasks)
    total = {key: sum(t[key] for t in tallies) for key in tallies[0] if key != 'failures'}
    failures = [f for t in tallies for f in t['failures']]
    assert not failures, failures[:3]
    assert total['compared'] == CASES
    # Both verdicts occur often. The kernel leaves to gudhi only what floating point
    # cannot decide (nearly collinear herders), besides the teams that cannot cage at
    # all (collinear, fewer than 3 distinct positions), which gudhi's path explains.
    assert total['caged'] > 0.1 * CASES and total['uncaged'] > 0.1 * CASES
    assert all(total[f'undecided {kind}'] == 0 for kind in KINDS if kind != 'near_collinear')
    assert 0 < total['undecided near_collinear'] < 0.8 * CASES / len(KINDS)


@pytest.mark.parametrize('n', [3, 4, 8, 16])
def test_a_regular_polygon_cages_its_centre_on_both_paths(n):
    angles = 2 * np.pi * np.arange(n) / n
    herders = np.c_[np.cos(angles), np.sin(angles)]
    fast = verify_cage(herders, np.array([[0.01, 0.02]]))
    assert fast.all_caged and fast.sheep[0].chain == tuple(range(n))
    assert not differences(
        fast, verify_cage_reference(herders, np.array([[0.01, 0.02]])), unique_triangulation=False
    )


def test_teams_beyond_the_kernel_take_the_gudhi_path():
    rng = np.random.default_rng(5)
    herders, sheep = rng.random((compiled_cage.MAX_HERDERS + 4, 2)), rng.random((3, 2))
    assert not differences(verify_cage(herders, sheep), verify_cage_reference(herders, sheep))
    many_sheep = rng.random((compiled_cage.MAX_SHEEP + 5, 2))
    assert not differences(
        verify_cage(herders[:8], many_sheep), verify_cage_reference(herders[:8], many_sheep)
    )


def test_the_kernels_margin_is_the_reports():
    rng = np.random.default_rng(9)
    for _ in range(200):
        herders, sheep = configuration('ring', rng)
        report = verify_cage_reference(herders, sheep)
        caged, margin = compiled_cage.min_cage_margin(herders, sheep)
        assert caged == report.all_caged
        if caged:
            assert margin == pytest.approx(report.min_margin, abs=1e-12)


def test_the_planners_margin_kernel_agrees_with_gudhi_beyond_verify_cages_limits():
    # verify_cage hands teams above 16 herders or 10 sheep to gudhi, but the planner's
    # compiled search asks the kernel at any size (treating a deferred case as no cage).
    rng = np.random.default_rng(17)
    decided = 0
    for _ in range(400):
        n, m = int(rng.integers(17, 25)), int(rng.integers(1, 17))
        angles = (np.arange(n) + rng.uniform(-0.4, 0.4, n)) * 2 * np.pi / n
        herders = rng.uniform(0.8, 1.2, (n, 1)) * np.c_[np.cos(angles), np.sin(angles)]
        sheep = rng.uniform(-0.8, 0.8, (m, 2))
        caged, margin = compiled_cage.min_cage_margin(herders, sheep)
        if margin == -np.inf:
            continue
        decided += 1
        report = verify_cage_reference(herders, sheep)
        assert caged == report.all_caged
        if caged:
            assert margin == pytest.approx(report.min_margin, abs=1e-12)
    assert decided > 350
