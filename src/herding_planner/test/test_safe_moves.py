"""Proposition 2 / Remark 1: safely connected moves, checked by hand and by simulation."""

import math

from herding_planner.caging.cage_verification import verify_cage
from herding_planner.caging.safe_moves import (
    are_safely_connected,
    check_move,
    is_safe_step,
    largest_safe_displacement,
    longest_safe_phase_at_speed,
    max_displacement,
)
import numpy as np
import pytest


def square(side=2.0, shift=(0.0, 0.0)):
    return np.array([[0, 0], [side, 0], [side, side], [0, side]], float) + np.asarray(shift)


def test_max_displacement_is_the_longest_herder_move():
    c0 = square()
    c1 = c0 + [[0.1, 0], [0, 0.3], [0, 0], [-0.2, 0]]
    assert max_displacement(c0, c1) == pytest.approx(0.3)
    with pytest.raises(ValueError, match='same herders'):
        max_displacement(c0, c1[:3])


def test_inequality_of_remark_1_is_strict():
    assert is_safe_step(1.0, 0.3, 0.39)
    assert not is_safe_step(1.0, 0.3, 0.4)


def test_time_and_displacement_forms_agree():
    margin, v_r, v_s = 0.6, 0.2, 0.08
    t_max = longest_safe_phase_at_speed(margin, v_r, v_s)
    assert t_max == pytest.approx(margin / (v_s + 2 * v_r))
    # At T = t_max the herders move eps_r = v_r T, which is the displacement limit for that T.
    assert largest_safe_displacement(margin, t_max, v_s) == pytest.approx(v_r * t_max)
    assert longest_safe_phase_at_speed(-0.1, v_r, v_s) == 0.0


def test_check_move_on_a_square():
    c0 = square()  # sheep at the centre: d = sqrt 2, omega = 1
    sheep = [[1.0, 1.0]]
    margin = math.sqrt(2) - 1.0
    small = c0 + [0.05, 0.0]  # eps_r = 0.05
    result = check_move(c0, small, sheep, herder_speed=0.2, sheep_speed=0.08)
    assert result.safe and result.reason == ''
    assert result.min_margin == pytest.approx(margin)
    assert result.max_displacement == pytest.approx(0.05)
    assert result.shortest_phase == pytest.approx(0.25)
    assert result.sheep_travel == pytest.approx(0.02)
    assert result.longest_phase == pytest.approx((margin - 0.1) / 0.08)
    assert result.slack == pytest.approx(margin - 0.12)

    big = c0 + [0.2, 0.0]  # 2 * 0.2 + 0.08 = 0.48 > 0.414
    result = check_move(c0, big, sheep, herder_speed=0.2, sheep_speed=0.08)
    assert not result.safe and 'not above' in result.reason
    assert not are_safely_connected(c0, big, sheep, 0.2, 0.08)


def test_a_move_from_a_non_cage_is_never_safe():
    c0 = square()
    result = check_move(c0, c0, [[5.0, 5.0]], herder_speed=0.2, sheep_speed=0.08)
    assert not result.safe and 'does not cage' in result.reason


def test_bad_speeds_are_rejected():
    with pytest.raises(ValueError, match='herder_speed'):
        check_move(square(), square(), [[1, 1]], herder_speed=0.0, sheep_speed=0.1)
    with pytest.raises(ValueError, match='sheep_speed'):
        check_move(square(), square(), [[1, 1]], herder_speed=0.2, sheep_speed=-1)


def test_no_sheep_escapes_a_move_that_passes_the_check():
    """Simulate worst-case-ish sheep (heading for the weakest point) during safe moves."""
    rng = np.random.default_rng(7)
    v_r, v_s, checked = 0.2, 0.08, 0
    for _ in range(300):
        c0 = square(4.0) + rng.normal(0, 0.15, (4, 2))
        sheep0 = np.array([[2.0, 2.0]]) + rng.normal(0, 0.3, (1, 2))
        c1 = c0 + rng.normal(0, 0.12, (4, 2))
        move = check_move(c0, c1, sheep0, v_r, v_s)
        if not move.safe:
            continue
        checked += 1
        duration = move.shortest_phase
        steps = 40
        s = sheep0[0].copy()
        for k in range(1, steps + 1):
            t = duration * k / steps
            c = c0 + (c1 - c0) * (t / duration)
            cage = verify_cage(c, [s]).sheep[0]
            assert cage.caged, (c0, c1, sheep0, t)
            if cage.weakest_segment:
                a, b = cage.weakest_segment
                goal = (c[a] + c[b]) / 2
                s = s + v_s * (duration / steps) * (goal - s) / np.linalg.norm(goal - s)
    assert checked > 50
