"""When the planner believes a herder's bridge has failed."""

from herding_planner.mission.bridge_watch import BridgeWatch
import pytest


def run(watch, until, step=0.05, speaking=('a', 'b', 'c'), start=0.0):
    """
    Check every ``step`` s from ``start`` to ``until``, the bridges in ``speaking`` heard at each.

    Returns every failure reported, with its time.
    """
    failures, t = [], start
    while t <= until + 1e-9:
        for name in speaking:
            watch.heard(name, t)
        failures += [(round(t, 2), name) for name, _ in watch.check(t)]
        t += step
    return failures


def test_a_bridge_silent_for_the_timeout_and_the_confirmation_fails_once():
    watch = BridgeWatch(timeout=2.0, confirm=0.5)
    run(watch, 1.0)
    failures = run(watch, 6.0, speaking=('a', 'b'), start=1.05)
    # Last heard at 1.0: silent beyond the 2 s timeout from 3.05, confirmed 0.5 s later.
    assert [n for _, n in failures] == ['c'] and 3.5 <= failures[0][0] <= 3.65
    assert run(watch, 7.0, speaking=('a', 'b'), start=6.05) == []
    # Heard again, then silent again: a second failure.
    watch.heard('c', 7.0)
    assert [n for _, n in run(watch, 11.0, speaking=('a', 'b'), start=7.05)] == ['c']


def test_nobody_fails_when_every_bridge_is_silent_at_once():
    watch = BridgeWatch(timeout=2.0)
    run(watch, 1.0)
    assert run(watch, 10.0, speaking=(), start=1.05) == []


def test_after_a_stall_of_the_checks_the_queued_statuses_are_waited_for():
    watch = BridgeWatch(timeout=2.0, confirm=0.0)  # the stall rule alone
    run(watch, 1.0)
    # This process stalls for 2.5 s; when it runs again "a" is processed first, then the
    # statuses of "b" and "c" that queued meanwhile.
    watch.heard('a', 3.5)
    assert watch.check(3.5) == []
    watch.heard('b', 3.55)
    watch.heard('c', 3.55)
    assert run(watch, 8.0, start=3.6) == []


def test_a_failed_herder_is_not_reported_again_and_a_voice_cancels_the_suspicion():
    watch = BridgeWatch(timeout=1.0, confirm=0.5)
    run(watch, 1.0)
    run(watch, 2.2, speaking=('a', 'b'), start=1.05)  # c silent 1.2 s: suspected, not failed yet
    watch.heard('c', 2.25)
    assert run(watch, 3.0, start=2.3) == []
    assert [n for _, n in run(watch, 5.0, speaking=('a', 'b'), start=3.05)] == ['c']
    for t in (5.05, 5.1, 9.0):
        watch.heard('a', t)
        watch.heard('b', t)
    assert watch.check(9.0, out_of_team={'c'}) == []


def test_bad_settings_are_refused():
    with pytest.raises(ValueError):
        BridgeWatch(timeout=0.0)
