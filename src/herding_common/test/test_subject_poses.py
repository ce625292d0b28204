"""Which mocap poses the planner keeps, and when a subject counts as missing."""

import math

from herding_common.subject_poses import SubjectPoses
import pytest

IDENTITY = (0.0, 0.0, 0.0, 1.0)


def test_valid_poses_are_kept_and_go_missing_after_the_timeout():
    poses = SubjectPoses(['a', 'b'], timeout=1.0, extent=(0, 0, 4, 3))
    assert poses.offer('a', 1.0, 2.0, 0.0, IDENTITY, 10.0) == ''
    positions, missing = poses.positions(['a', 'b'], 10.5)
    assert positions[0].tolist() == [1.0, 2.0] and math.isnan(positions[1, 0]) and missing == ['b']
    assert poses.age('a', 10.5) == pytest.approx(0.5) and poses.age('b', 10.5) == math.inf
    assert poses.positions(['a'], 11.2)[1] == ['a']


@pytest.mark.parametrize(
    'x, y, z, q, problem',
    [
        (math.nan, 1.0, 0.0, IDENTITY, 'NaN or infinite'),
        (1.0, 1.0, 0.0, (0.0, 0.0, math.nan, math.nan), 'NaN or infinite'),
        (0.0, 0.0, 0.0, IDENTITY, 'exactly at the origin'),
        (1.0, 1.0, 0.0, (0.0, 0.0, 0.0, 0.5), 'norm 0.500'),
        (9.0, 1.0, 0.0, IDENTITY, 'outside the map'),
        (3.5, 1.0, 0.0, IDENTITY, 'jumped'),
    ],
)
def test_occluded_or_impossible_poses_are_refused_and_keep_aging(x, y, z, q, problem):
    poses = SubjectPoses(['a'], timeout=1.0, extent=(0, 0, 4, 3))
    poses.offer('a', 1.0, 1.0, 0.0, IDENTITY, 5.0)
    assert problem in poses.offer('a', x, y, z, q, 6.0)
    assert poses.age('a', 6.0) == pytest.approx(1.0)  # the refused pose did not refresh it


def test_a_jump_makes_the_subject_missing_until_poses_agree_with_it():
    poses = SubjectPoses(['a'], timeout=1.0, confirm=3)
    poses.offer('a', 1.0, 1.0, 0.0, IDENTITY, 0.0)
    assert 'jumped' in poses.offer('a', 2.0, 1.0, 0.0, IDENTITY, 0.01)  # 100 m/s
    assert poses.positions(['a'], 0.01)[1] == ['a']  # neither the old nor the new place
    assert 'jumped' in poses.offer('a', 2.0, 1.0, 0.0, IDENTITY, 0.02)
    assert poses.offer('a', 2.0, 1.0, 0.0, IDENTITY, 0.03) == ''  # carried there, really
    assert poses.positions(['a'], 0.03)[0][0].tolist() == [2.0, 1.0]
    # A one-pose glitch: back on the track, the subject is there again at once.
    assert 'jumped' in poses.offer('a', 3.0, 2.0, 0.0, IDENTITY, 0.04)
    assert poses.offer('a', 2.0, 1.0, 0.0, IDENTITY, 0.05) == ''
    assert poses.positions(['a'], 0.05)[1] == []


def test_a_robot_that_jumped_stays_unseen_until_it_is_back_where_it_could_be():
    # A herder at 0.5 m/s at most: 100 poses 1 m off (a second of a mocap glitch at
    # 100 Hz) confirm nothing; back at its place, it is seen again at once.
    poses = SubjectPoses(['h', 's'], timeout=1.0, confirm=3, robots=['h'], robot_max_speed=0.5)
    poses.offer('h', 1.0, 1.0, 0.0, IDENTITY, 0.0)
    for k in range(1, 101):
        assert 'jumped' in poses.offer('h', 2.0, 1.0, 0.0, IDENTITY, 0.01 * k)
        assert poses.jumped('h') and poses.positions(['h'], 0.01 * k)[1] == ['h']
    assert poses.offer('h', 1.02, 1.0, 0.0, IDENTITY, 1.02) == ''
    assert not poses.jumped('h') and poses.positions(['h'], 1.02)[0][0].tolist() == [1.02, 1.0]
    # A pose that stays where it jumped is never taken, however long: the robot was told to
    # hold while unseen, so its motion counts for one timeout at most.
    for k in range(1, 1001):
        poses.offer('h', 2.1, 1.0, 0.0, IDENTITY, 1.02 + 0.01 * k)
    assert poses.last_kept('h') == (1.02, 1.0) and poses.age('h', 11.02) == pytest.approx(10.0)
    # The sheep keep the confirmation rule.
    poses.offer('s', 1.0, 1.0, 0.0, IDENTITY, 0.0)
    assert [poses.offer('s', 2.0, 1.0, 0.0, IDENTITY, 0.01 * k) == '' for k in (1, 2, 3)] == [
        False,
        False,
        True,
    ]


def test_robots_must_be_subjects():
    with pytest.raises(ValueError, match='not among the subjects'):
        SubjectPoses(['a'], timeout=1.0, robots=['b'])


def test_unknown_subjects_and_older_stamps_change_nothing():
    poses = SubjectPoses(['a'], timeout=1.0)
    assert "unknown subject 'z'" in poses.offer('z', 1.0, 1.0, 0.0, IDENTITY, 1.0)
    poses.offer('a', 1.0, 1.0, 0.0, IDENTITY, 2.0)
    poses.offer('a', 3.0, 3.0, 0.0, IDENTITY, 1.5)  # arrived late: an older pose
    assert poses.positions(['a'], 2.0)[0][0].tolist() == [1.0, 1.0]
    assert poses.last_kept('a') == (1.0, 1.0)


def test_duplicate_names_or_a_bad_timeout_are_refused():
    with pytest.raises(ValueError, match='unique'):
        SubjectPoses(['a', 'a'], timeout=1.0)
    with pytest.raises(ValueError, match='timeout'):
        SubjectPoses(['a'], timeout=0.0)


def test_a_robot_jump_is_taken_after_robot_confirm_poses_if_that_is_set():
    # The simulated sheep's rule: a herder really carried away is seen there in the end.
    poses = SubjectPoses(['h'], timeout=1.0, robots=['h'], robot_max_speed=0.5, robot_confirm=5)
    poses.offer('h', 1.0, 1.0, 0.0, IDENTITY, 0.0)
    kept = [poses.offer('h', 2.0, 1.0, 0.0, IDENTITY, 0.01 * k) == '' for k in range(1, 7)]
    assert kept == [False, False, False, False, True, True]
    assert poses.positions(['h'], 0.06)[0][0].tolist() == [2.0, 1.0]
