"""Map files: the shipped maps load, and bad files are refused with a clear reason."""

import textwrap

from herding_planner.planning.maps import load_map, MapError, shipped_map, shipped_maps_directory
import numpy as np
import pytest

SHIPPED = ['lab_narrow_passage', 'lab_clutter', 'lab_corridor', 'lab_empty']


@pytest.mark.parametrize('name', SHIPPED)
def test_shipped_maps_load_with_a_start_that_cages(name):
    from herding_planner.caging.cage_verification import verify_cage

    herding_map = shipped_map(name)
    assert herding_map.name == name
    assert herding_map.workspace.extent == (0.0, 0.0, 8.0, 5.0)  # the paper's lab field
    assert herding_map.goal.area > 0
    assert verify_cage(herding_map.start_herders, herding_map.start_sheep).all_caged
    assert not herding_map.contains_goal(herding_map.start_sheep).any()


def test_the_narrow_passage_is_narrower_than_the_start_cage():
    herding_map = shipped_map('lab_narrow_passage')
    herders = herding_map.start_herders
    cage_width = np.ptp(herders[:, 1]) + 2 * herding_map.workspace.robot_radius
    wall_bottom, wall_top = herding_map.workspace.obstacles
    opening = wall_top.bounds[1] - wall_bottom.bounds[3]
    assert opening < cage_width  # the team has to deform to get through


def test_unknown_shipped_map_lists_the_available_ones():
    with pytest.raises(MapError, match='lab_narrow_passage'):
        shipped_map('no_such_map')
    assert (shipped_maps_directory() / 'lab_empty.yaml').is_file()


def write(tmp_path, text):
    path = tmp_path / 'map.yaml'
    path.write_text(textwrap.dedent(text))
    return path


GOOD = """
    bounds: [0, 0, 8, 5]
    obstacles:
      - [[3, 0], [4, 0], [4, 2], [3, 2]]
      - {exterior: [[5, 3], [6, 3], [6, 4], [5, 4]], holes: []}
      - [6.5, 0.2, 7.0, 0.7]
    goal: [[6, 1], [7.5, 1], [7.5, 2.5], [6, 2.5]]
"""


def test_a_good_map_file(tmp_path):
    herding_map = load_map(write(tmp_path, GOOD))
    assert herding_map.name == 'map' and len(herding_map.workspace.obstacles) == 3
    assert herding_map.contains_goal([[7, 2], [1, 1]]).tolist() == [True, False]
    assert herding_map.workspace.robot_radius == 0.12


@pytest.mark.parametrize(
    'text, problem',
    [
        ('bounds: [0, 0, 8, 5\n', 'not valid YAML'),
        ('goal: [1, 1, 2, 2]\n', "missing 'bounds'"),
        ('bounds: [0, 0, 8, 5]\ngoal: [1, 1, 2, 2]\ncolour: red\n', 'unknown keys'),
        (
            'bounds: [0, 0, 8, 5]\nobstacles: [[[1, 1], [3, 3], [3, 1], [1, 3]]]\ngoal: [5, 1, '
            '6, 2]\n',
            'obstacles\\[0\\].*self-intersecting',
        ),
        ('bounds: [0, 0, 8, 5]\ngoal: [7, 4, 9, 6]\n', 'goal is not inside the bounds'),
        (
            'bounds: [0, 0, 8, 5]\nobstacles: [[4, 1, 7, 4]]\ngoal: [5, 2, 6, 3]\n',
            'goal is covered by obstacles',
        ),
        ('bounds: [0, 0, 8, 5]\ngoal: [5, 2, 6, 3]\nrobot_radius: -1\n', 'robot_radius'),
        ('bounds: [0, 0, 8, 5]\ngoal: [5, 2, 5, 3]\n', 'rectangle .* is empty'),
        ('bounds: [[0, 0], [1, 1]]\ngoal: [5, 2, 6, 3]\n', 'at least 3 corners'),
        (
            'bounds: [0, 0, 8, 5]\ngoal: [5, 2, 6, 3]\nstart: {herders: [[1, 1]], sheep: [[.nan, '
            '1]]}\n',
            'start.sheep',
        ),
        (
            'bounds: [0, 0, 8, 5]\nobstacles: [[0, 0, 2, 2]]\ngoal: [5, 2, 6, 3]\n'
            'start: {herders: [[1, 1]], sheep: [[3, 3]]}\n',
            'start.herders \\[0\\] are not in free space',
        ),
    ],
)
def test_bad_map_files_are_refused_naming_the_problem(tmp_path, text, problem):
    with pytest.raises(MapError, match=problem):
        load_map(write(tmp_path, text))


def test_missing_file(tmp_path):
    with pytest.raises(MapError, match='cannot read'):
        load_map(tmp_path / 'absent.yaml')
