"""A HERDING phase that the planner fails to end in time ends by itself."""

import math

from herding_common.phase import Phase
from herding_common.phase_expiry import PhaseExpiry


def test_herding_turns_into_repulsion_after_its_duration_and_the_grace():
    expiry = PhaseExpiry(grace=0.1)
    expiry.update(Phase.HERDING, 7, 0.5, now=10.0)
    assert expiry.phase(10.55) == Phase.HERDING
    expiry.update(Phase.HERDING, 7, 0.5, now=10.3)  # the heartbeat re-sends step 7: no new clock
    assert expiry.phase(10.65) == Phase.REPULSION and expiry.expired(10.65)
    expiry.update(Phase.REPULSION, 8, 0.5, now=10.7)
    expiry.update(Phase.HERDING, 9, 0.4, now=11.2)  # a new herding step starts a new clock
    assert expiry.phase(11.6) == Phase.HERDING and expiry.phase(11.75) == Phase.REPULSION


def test_other_phases_and_untimed_herding_do_not_expire():
    expiry = PhaseExpiry()
    assert expiry.phase(0.0) is None
    expiry.update(Phase.ACQUIRING, 1, 3.0, now=0.0)
    assert expiry.phase(100.0) == Phase.ACQUIRING
    for duration in (0.0, math.nan):
        expiry.update(Phase.HERDING, 2 if duration == 0.0 else 3, duration, now=0.0)
        assert expiry.phase(100.0) == Phase.HERDING
