"""The one Phase enum is herding_msgs/Phase: the same names with the same numbers."""

from herding_common.phase import MOVING_PHASES, Phase, phase_name
from herding_msgs.msg import Phase as PhaseMsg


def test_every_phase_is_the_message_constant_of_that_name():
    constants = {
        name: getattr(PhaseMsg, name)
        for name in dir(PhaseMsg)
        if name.isupper() and isinstance(getattr(PhaseMsg, name), int)
    }
    assert constants == {p.name: p.value for p in Phase}


def test_herders_move_only_while_acquiring_or_herding():
    assert MOVING_PHASES == {Phase.ACQUIRING, Phase.HERDING}


def test_an_unknown_phase_number_is_named_as_such():
    assert phase_name(2) == 'HERDING'
    assert phase_name(9) == 'UNKNOWN(9)'
