"""
The passage study (benchmarks/passage_cage.py): the widest cage at lab_clutter's tightest place.

Its cage is checked independently of the study's own cost: caged by the gudhi reference, every
herder in the free space and two robot radii from the others, the sheep the planner's spacing
apart, the flock at the place.
"""

import pathlib
import sys

from herding_planner.caging.cage_verification import verify_cage_reference
from herding_planner.planning.maps import map_from_spec
from herding_planner.planning.team_motion import robots_apart
import numpy as np
import pytest
import shapely

BENCHMARKS = pathlib.Path(__file__).resolve().parents[1] / 'benchmarks'
sys.path.insert(0, str(BENCHMARKS))
import passage_cage  # noqa: E402, I100


def test_a_cage_straddling_lab_clutters_gap_is_wider_than_any_ring_inside_it():
    found = passage_cage.measure(passage_cage.parse_args(['--sheep', '2', '--starts', '3']))
    margin, herders, sheep = found.widest
    assert found.penalty == 0
    report = verify_cage_reference(herders, sheep)
    assert report.all_caged and report.min_margin == pytest.approx(margin, abs=1e-9)
    # Above the planner's floor (0.12 m), where the widest ring inside the passage is below it.
    assert margin > 0.12 > found.inside[0]
    assert found.clearance < 0.5  # the place is the gap, not open floor
    assert shapely.contains_xy(found.free, herders[:, 0], herders[:, 1]).all()
    assert robots_apart(herders, map_from_spec('lab_clutter').workspace.robot_radius)
    assert np.linalg.norm(sheep[0] - sheep[1]) >= passage_cage.SHEEP_SPACING
    assert np.linalg.norm(sheep.mean(axis=0) - found.centre) < 0.05
