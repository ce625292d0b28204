"""The escape check judges a simulated mission on its ground truth (no ROS)."""

from herding_bringup.mission_check import check_escapes
from herding_bringup.mission_log import MissionLogWriter, read_mission_log
import numpy as np

RING = [
    [np.cos(a), np.sin(a)] for a in np.linspace(0, 2 * np.pi, 6, endpoint=False)
]  # 1 m around the sheep


def _log(tmp_path, records):
    writer = MissionLogWriter(tmp_path / 'mission.jsonl')
    writer.write(
        {
            'type': 'meta',
            't': 0.0,
            'map': 'test',
            'herders': [f'herder_{i}' for i in range(6)],
            'sheep': ['sheep_0'],
            'goal': [],
        }
    )
    for t, (measured, truth) in enumerate(records):
        record = {'type': 'poses', 't': float(t), 'herders': measured[0], 'sheep': measured[1]}
        if truth is not None:
            record.update(true_herders=truth[0], true_sheep=truth[1])
        writer.write(record)
    writer.close()
    return read_mission_log(tmp_path / 'mission.jsonl')


def test_a_mocap_jump_that_only_the_measured_poses_show_is_no_escape(tmp_path):
    caged = (RING, [[0.0, 0.0]])
    jumped = (RING, [[2.0, 0.0]])  # the sheep reported 2 m off, outside the ring
    log = _log(tmp_path, [(caged, caged), (jumped, caged), (caged, caged)])
    assert log.has_truth
    check = check_escapes(log)
    assert check.judged_on == 'ground truth' and check.records_checked == 3 and check.escapes == 0


def test_a_true_escape_counts_even_if_the_measured_poses_hide_it(tmp_path):
    caged, out = (RING, [[0.0, 0.0]]), (RING, [[2.0, 0.0]])
    log = _log(tmp_path, [(caged, caged), (caged, out)])
    check = check_escapes(log)
    assert check.escapes == 1 and check.first_escape == 1.0


def test_a_log_without_the_truth_is_judged_on_the_measured_poses(tmp_path):
    caged, out = (RING, [[0.0, 0.0]]), (RING, [[2.0, 0.0]])
    log = _log(tmp_path, [(caged, None), (out, None)])
    check = check_escapes(log)
    assert not log.has_truth and check.judged_on == 'measured poses' and check.escapes == 1


def test_unseen_measured_subjects_are_logged_as_nan_and_the_truth_still_judges(tmp_path):
    caged = (RING, [[0.0, 0.0]])
    log = _log(tmp_path, [(caged, caged), ((RING, [None]), caged)])
    assert np.isnan(log.sheep[1]).all() and not np.isnan(log.true_sheep[1]).any()
    assert check_escapes(log).records_checked == 2
