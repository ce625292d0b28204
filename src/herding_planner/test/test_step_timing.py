"""
Which share of a path step the scheduler sends, and for how long.

Proposition 2 for the measured state, and the wear floor (a step may not let the sheep wear the
cage thinner).
"""

from herding_planner.caging.cage_verification import verify_cage
from herding_planner.mission.mission_state import MissionConfig
from herding_planner.mission.step_timing import choose_step
import numpy as np

SHEEP = np.array([[1.5, 1.5]])
# Six herders round the sheep, the ring 0.2 m off its centre towards +x: margin 0.10 m.
RING = (
    SHEEP[0]
    + [0.2, 0.0]
    + 0.6 * np.c_[np.cos(2 * np.pi * np.arange(6) / 6), np.sin(2 * np.pi * np.arange(6) / 6)]
)
SLACK = 0.03


def _worst_margin(choice, config):
    """Return the margin the sheep leave at the move's end if they run at v_s all its phase."""
    return (
        verify_cage(choice.configuration, SHEEP).min_margin - config.sheep_speed * choice.duration
    )


def test_without_a_wear_floor_a_step_may_wear_the_cage_down_to_the_slack():
    config = MissionConfig()
    away = choose_step(RING, RING + [0.03, 0.0], SHEEP, SLACK, config, 0.0)
    assert away.configuration is not None
    assert SLACK < _worst_margin(away, config) < 0.06  # from 0.10 m


def test_a_step_that_would_wear_the_cage_below_the_wear_floor_is_cut_to_a_share_that_does_not():
    config = MissionConfig(wear_floor=0.08)
    assert verify_cage(RING, SHEEP).min_margin > 0.08
    away = choose_step(RING, RING + [0.03, 0.0], SHEEP, SLACK, config, 0.0)
    assert away.configuration is not None and away.fraction < 1.0
    assert _worst_margin(away, config) >= 0.08
    # Sheep poses 0.3 s old: they may have run that much further.
    late = choose_step(RING, RING + [0.03, 0.0], SHEEP, SLACK, config, 0.3)
    assert late.configuration is None and 'wear the cage below 0.080 m' in late.why_unsafe
    # A step that centres the ring on the sheep widens the cage: it is taken as without the floor.
    towards = choose_step(RING, RING - [0.03, 0.0], SHEEP, SLACK, config, 0.0)
    plain = choose_step(RING, RING - [0.03, 0.0], SHEEP, SLACK, MissionConfig(), 0.0)
    assert towards.fraction == plain.fraction and towards.duration == plain.duration


def test_below_the_wear_floor_a_step_keeps_the_measured_margin():
    config = MissionConfig(wear_floor=0.2)  # above the cage's 0.10 m: keep that
    away = choose_step(RING, RING + [0.03, 0.0], SHEEP, SLACK, config, 0.0)
    assert away.configuration is None
    towards = choose_step(RING, RING - [0.03, 0.0], SHEEP, SLACK, config, 0.0)
    assert towards.configuration is not None and _worst_margin(towards, config) >= 0.10 - 1e-12
