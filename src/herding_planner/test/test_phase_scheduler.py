"""
The mission's phase scheduler without ROS.

acquisition, planning hand-off, steps checked with Proposition 2 for the measured state, repulsion
length, holds and the end.
"""

import dataclasses
import re

from herding_common.phase import Phase
from herding_planner.mission.phase_scheduler import EventKind, MissionConfig, MissionScheduler
from herding_planner.planning.maps import shipped_map
from herding_planner.planning.rrt_caging_planner import CagingPlanner, PlannerConfig, PlanResult
import numpy as np
import pytest

MAP = shipped_map('lab_small')


def test_a_flock_not_yet_caged_is_acquired_then_planned_for():
    # Six herders on a half ring above the sheep: the bottom is open.
    a = np.radians(np.arange(6) * 36.0)
    sheep = np.array([[1.5, 1.5]])
    herders = sheep[0] + 0.8 * np.c_[np.cos(a), np.sin(a)]
    scheduler = MissionScheduler(MAP, len(herders), MissionConfig(safety_margin=0.1))
    scheduler.start()
    scheduler.update(0.0, herders, sheep)
    s = scheduler.state
    assert s.phase == Phase.ACQUIRING and s.targets.shape == herders.shape
    assert s.phase_duration > s.herding_duration > 0  # the arrival time, plus settling
    targets = s.targets.copy()
    # Before the herders arrive nothing changes; once they are in place the cage is
    # verified and a plan is requested from the measured state.
    scheduler.update(0.1, herders, sheep)
    assert s.phase == Phase.ACQUIRING
    scheduler.update(0.2, targets, sheep)
    assert s.phase == Phase.HOLDING and any(e.kind == EventKind.CAGE_ACQUIRED for e in s.events)
    scheduler.update(0.3, targets, sheep)
    request = scheduler.take_plan_request()
    assert request is not None and np.allclose(request[0], targets)


def test_steps_alternate_herding_and_repulsion_and_the_mission_ends_in_the_goal():
    herders, sheep = MAP.start_herders, MAP.start_sheep
    config = MissionConfig(repulsion_ratio=2.0)
    scheduler = MissionScheduler(MAP, len(herders), config)
    scheduler.start()
    scheduler.update(0.0, herders, sheep)  # already caged: plan next
    assert any(e.kind == EventKind.ALREADY_CAGED for e in scheduler.state.events)
    scheduler.update(0.05, herders, sheep)
    request = scheduler.take_plan_request()
    assert request is not None and scheduler.state.phase == Phase.HOLDING
    planner_config = PlannerConfig(sheep_spacing=0.3, min_margin=0.1, step_slack=config.path_slack)
    plan = CagingPlanner(MAP, planner_config).plan(*request)
    assert plan.success
    scheduler.accept_plan(plan, 1.0)
    t, c, f = 1.0, herders.copy(), sheep.copy()
    for _ in range(400):
        scheduler.update(t, c, f)
        s = scheduler.state
        if s.phase == Phase.HERDING:
            assert s.phase_duration > 0
            # Proposition 2 holds with the slack for the phase as commanded.
            eps_r = np.hypot(*(s.targets - c).T).max()
            margin = scheduler.monitor(c, f).min_margin
            assert margin - 2 * eps_r - config.sheep_speed * s.phase_duration > config.path_slack
            if 'of it' not in s.reason:  # a full path step: the count in a row starts over
                assert s.replans_in_a_row == 0
            c = s.targets.copy()  # the herders arrive
            herding = s.phase_duration
            t += herding
            scheduler.update(t, c, f)
            assert s.phase == Phase.REPULSION and s.phase_duration == pytest.approx(2.0 * herding)
            f = plan.sheep[min(s.path_index, plan.steps)]  # the sheep do as predicted
            t += s.phase_duration
        elif s.phase == Phase.DONE:
            break
        else:
            t += 0.05
    assert scheduler.state.phase == Phase.DONE and scheduler.state.success
    assert scheduler.state.steps >= plan.steps


def test_a_herding_phase_ends_once_the_herders_are_at_their_waypoints():
    herders, sheep = MAP.start_herders, MAP.start_sheep
    scheduler = _herding_with(herders, sheep, MissionConfig(repulsion_ratio=2.0))
    s = scheduler.state
    assert s.phase_duration > 0.2
    targets, started = s.targets.copy(), s.phase_start
    # On the way (3 mm short of the waypoints): the phase runs on.
    scheduler.update(started + 0.05, targets + [0.003, 0.0], sheep)
    assert s.phase == Phase.HERDING
    # Within step_arrival_tolerance of every waypoint, long before the phase's end: the sheep
    # would only run for the rest of it. The repulsion is ratio x the herding time taken.
    there = targets + 0.001
    scheduler.update(started + 0.1, there, sheep)
    assert s.phase == Phase.REPULSION and s.phase_start == pytest.approx(started + 0.1)
    assert s.phase_duration == pytest.approx(2.0 * 0.1)


def test_a_partial_plan_is_followed_to_its_end_and_the_mission_plans_on_from_there():
    herders, sheep = MAP.start_herders, MAP.start_sheep
    config = MissionConfig()
    scheduler = MissionScheduler(MAP, len(herders), config)
    scheduler.start()
    scheduler.update(0.0, herders, sheep)
    scheduler.update(0.05, herders, sheep)
    request = scheduler.take_plan_request()
    full = CagingPlanner(
        MAP, PlannerConfig(sheep_spacing=0.3, min_margin=0.1, step_slack=config.path_slack)
    ).plan(*request)
    assert full.success and full.steps > 4
    # The first three steps of the path, as a planner short of the goal returns them.
    partial = dataclasses.replace(
        full,
        configurations=full.configurations[:4],
        sheep=full.sheep[:4],
        margins=full.margins[:4],
        partial=True,
        flock_progress=0.3,
        path_length=2.0,
    )
    scheduler.accept_plan(partial, 1.0)
    assert scheduler.state.events[-1].text.startswith(
        'partial plan (no path to the goal in this attempt): 3 steps'
    )
    t, c, f = 1.0, herders.copy(), sheep.copy()
    for _ in range(200):
        scheduler.update(t, c, f)
        s = scheduler.state
        if scheduler.awaiting_plan:
            break
        if s.phase == Phase.HERDING:
            c = s.targets.copy()  # the herders arrive, the sheep do as predicted
            f = partial.sheep[min(s.path_index, partial.steps)]
        t += max(s.phase_duration, 0.05)
    s = scheduler.state
    assert scheduler.awaiting_plan and not s.finished
    assert s.path_index == 3 and np.allclose(c, partial.configurations[-1])
    assert s.events[-1].kind == EventKind.REPLAN and 'the partial path ended' in s.events[-1].text
    herders_now, sheep_now, _ = scheduler.take_plan_request()  # from where the path ended
    assert np.allclose(herders_now, partial.configurations[-1]) and np.allclose(
        sheep_now, partial.sheep[-1]
    )


def test_a_step_unsafe_for_the_measured_sheep_is_not_taken():
    herders, sheep = MAP.start_herders, MAP.start_sheep
    scheduler = MissionScheduler(MAP, len(herders), MissionConfig())
    scheduler.start()
    scheduler.update(0.0, herders, sheep)
    scheduler.update(0.05, herders, sheep)
    plan = CagingPlanner(MAP, PlannerConfig()).plan(*scheduler.take_plan_request())
    scheduler.accept_plan(plan, 0.1)
    # The sheep is measured right next to a herder: no move keeps Proposition 2.
    near = herders[0] + np.array([-0.13, 0.0])
    for k in range(6):
        scheduler.update(0.2 + k, herders, near[None])
        assert scheduler.state.phase != Phase.HERDING
    assert scheduler.state.replans >= 1 or scheduler.state.phase == Phase.HOLDING


def test_the_mission_gives_up_after_max_replans_failed_attempts_in_a_row():
    herders, sheep = MAP.start_herders, MAP.start_sheep
    scheduler = MissionScheduler(MAP, len(herders), MissionConfig(max_replans=2))
    scheduler.start()
    t = 0.0
    for attempt in range(1, 4):
        request = None
        while request is None:
            scheduler.update(t, herders, sheep)
            request = scheduler.take_plan_request()
            t += 0.5
        scheduler.accept_plan(PlanResult(False, 'time out'), t)
        assert scheduler.state.replans_in_a_row == scheduler.state.replans == attempt
        assert scheduler.state.finished == (attempt == 3)
    assert (
        '3 attempts in a row' in scheduler.state.reason and scheduler.state.phase == Phase.HOLDING
    )


def test_old_sheep_poses_shorten_the_herding_phase_by_their_age():
    # The sheep may have wandered since they were measured: Proposition 2's time budget
    # counts from the poses' stamps. Same state, same step; only the poses' age differs:
    # older poses give a shorter phase for the same move, or a shorter move.
    herders, sheep = MAP.start_herders, MAP.start_sheep
    durations, moves = {}, {}
    for age in (0.0, 0.3, 30.0):
        scheduler = MissionScheduler(MAP, len(herders), MissionConfig())
        scheduler.start()
        scheduler.update(0.0, herders, sheep)
        scheduler.update(0.05, herders, sheep)
        plan = CagingPlanner(
            MAP, PlannerConfig(min_margin=0.1, step_slack=MissionConfig().path_slack, seed=3)
        ).plan(*scheduler.take_plan_request())
        assert plan.success
        scheduler.accept_plan(plan, 0.1)
        scheduler.update(0.2, herders, sheep, sheep_age=age)
        s = scheduler.state
        durations[age] = s.phase_duration if s.phase == Phase.HERDING else None
        if s.phase == Phase.HERDING:
            margin = scheduler.monitor(herders, sheep).min_margin
            eps_r = moves[age] = np.hypot(*(s.targets - herders).T).max()
            v_s, slack = scheduler.config.sheep_speed, scheduler.config.path_slack
            assert margin - 2 * eps_r - v_s * (age + s.phase_duration) > slack
    assert durations[0.0] is not None
    assert (
        durations[0.3] is None or moves[0.3] < moves[0.0] - 1e-9 or durations[0.3] < durations[0.0]
    )
    assert durations[30.0] is None  # a half-minute-old flock: no step at all


def _herding_with(herders, sheep, config=None):
    config = config or MissionConfig()
    scheduler = MissionScheduler(MAP, len(herders), config)
    scheduler.start()
    scheduler.update(0.0, herders, sheep)
    scheduler.update(0.05, herders, sheep)
    planner_config = PlannerConfig(min_margin=0.1, step_slack=MissionConfig().path_slack)
    plan = CagingPlanner(MAP, planner_config).plan(*scheduler.take_plan_request())
    scheduler.accept_plan(plan, 0.1)
    scheduler.update(0.2, herders, sheep)
    assert scheduler.state.phase == Phase.HERDING
    return scheduler


def _five_on_a_ring():
    sheep = MAP.start_sheep
    a = 2 * np.pi * np.arange(5) / 5
    return sheep[0] + 0.75 * np.c_[np.cos(a), np.sin(a)], sheep


def test_a_failed_herder_standing_still_stays_in_the_cage_and_the_others_move_around_it():
    herders, sheep = _five_on_a_ring()
    scheduler = _herding_with(herders, sheep)
    scheduler.declare_failed(2, 0.3, 'its bridge has been silent for 1.0 s', position=herders[2])
    s = scheduler.state
    assert s.phase == Phase.HOLDING and 'herder 2 failed' in s.reason
    assert scheduler.available == [0, 1, 3, 4] and scheduler.members(herders) == [0, 1, 2, 3, 4]
    scheduler.update(0.35, herders, sheep)  # the cage still holds: re-form by planning
    scheduler.update(0.4, herders, sheep)
    assert any(e.kind == EventKind.REFORMING for e in s.events)
    members, flock, fixed = scheduler.take_plan_request()
    assert fixed.tolist() == [False, False, True, False, False]
    planner_config = PlannerConfig(min_margin=0.1, step_slack=MissionConfig().path_slack)
    plan = CagingPlanner(MAP, planner_config).plan(members, flock, fixed)
    assert plan.success, plan.reason
    assert np.all(plan.configurations[:, 2] == herders[2])  # it never moves on the path
    assert np.ptp(plan.configurations[:, 0], axis=0).max() > 0.1
    # If it moves after all (or its pose is lost), the cage stops counting on it.
    scheduler.accept_plan(plan, 0.5)
    moved = herders.copy()
    moved[2] += [0.2, 0.0]
    report = scheduler.monitor(moved, sheep)
    assert scheduler.members(moved) == [0, 1, 3, 4] and 2 not in report.sheep[0].chain
    assert s.phase == Phase.HOLDING and 're-forming' in s.reason


def test_a_failed_herder_that_is_gone_leaves_the_others_to_re_form_the_cage():
    herders, sheep = _five_on_a_ring()
    scheduler = _herding_with(herders, sheep)
    scheduler.declare_failed(2, 0.3, 'declared failed', position=None)
    lost = herders.copy()
    lost[2] = np.nan
    report = scheduler.monitor(lost, sheep)
    assert report.all_caged and set(report.sheep[0].chain) <= {0, 1, 3, 4}
    # Four of a ring of five leave a thin cage: it is widened before the others plan.
    assert report.min_margin < scheduler.config.recovery_margin
    (members, flock, fixed), lost = _widen_until_plan_request(scheduler, lost, sheep, 0.35)
    assert len(members) == 4 and not fixed.any()
    assert np.allclose(members, lost[[0, 1, 3, 4]]) and np.isnan(lost[2]).all()
    assert scheduler.monitor(lost, sheep).min_margin >= scheduler.config.recovery_margin


def _widen_until_plan_request(scheduler, herders, sheep, t):
    """
    Run widening moves (the herders arrive, the sheep stay) until a plan is asked for.

    (the request, where the herders are then). Every move must pass Proposition 2 with the
    slack for the phase as commanded, and keep the cage.
    """
    config, herders = scheduler.config, herders.copy()
    for _ in range(4 * config.max_recovery_steps):
        scheduler.update(t, herders, sheep)
        request = scheduler.take_plan_request()
        if request is not None:
            return request, herders
        s = scheduler.state
        if s.phase == Phase.HERDING:
            assert 'widening the cage' in s.reason
            moving = np.isfinite(herders).all(axis=1)
            margin = scheduler.monitor(herders, sheep).min_margin
            eps_r = np.hypot(*(s.targets[moving] - herders[moving]).T).max()
            assert margin - 2 * eps_r - config.sheep_speed * s.phase_duration > config.step_slack
            herders[moving] = s.targets[moving]
            assert scheduler.monitor(herders, sheep).min_margin > margin
        t += max(s.phase_duration, 0.05)
    raise AssertionError('no plan request')


def test_a_thin_cage_is_widened_in_safe_moves_before_planning():
    # One sheep far off the centre of a ring of six: a margin of a few centimetres.
    sheep = np.array([[1.5, 1.5]])
    a = 2 * np.pi * np.arange(6) / 6
    herders = sheep[0] + [0.26, 0.0] + 0.6 * np.c_[np.cos(a), np.sin(a)]
    config = MissionConfig(safety_margin=0.03, recovery_margin=0.1)
    scheduler = MissionScheduler(MAP, len(herders), config)
    start = scheduler.monitor(herders, sheep).min_margin
    assert config.step_slack < start < 0.05
    scheduler.start()
    scheduler.update(0.0, herders, sheep)
    assert any(e.kind == EventKind.ALREADY_CAGED for e in scheduler.state.events)
    (members, flock, fixed), widened = _widen_until_plan_request(scheduler, herders, sheep, 0.05)
    assert np.allclose(members, widened) and np.allclose(flock, sheep)
    assert scheduler.monitor(widened, sheep).min_margin >= config.recovery_margin
    events = scheduler.state.events
    assert any(e.kind == EventKind.WIDENING for e in events)
    assert any(e.kind == EventKind.CAGE_WIDENED for e in events)
    # Without widening the same cage is planned from as it stands.
    plain = MissionScheduler(
        MAP, len(herders), MissionConfig(safety_margin=0.03, recovery_margin=0.0)
    )
    plain.start()
    plain.update(0.0, herders, sheep)
    plain.update(0.05, herders, sheep)
    members, _, _ = plain.take_plan_request()
    assert np.allclose(members, herders)


def _ring_off_centre(offset):
    """Six herders round one sheep, the ring shifted by ``offset`` [m]: margin 0.30 - offset."""
    sheep = np.array([[1.5, 1.5]])
    a = 2 * np.pi * np.arange(6) / 6
    return sheep[0] + [offset, 0.0] + 0.6 * np.c_[np.cos(a), np.sin(a)], sheep


def test_a_cage_too_thin_to_widen_or_plan_from_holds_for_the_flock_to_settle_then_widens():
    herders, sheep = _ring_off_centre(0.279)
    config = MissionConfig(safety_margin=0.01, recovery_margin=0.1)
    scheduler = MissionScheduler(MAP, len(herders), config)
    assert (
        config.step_slack
        < scheduler.monitor(herders, sheep).min_margin
        < config.step_slack + 0.002
    )
    scheduler.start()
    scheduler.update(0.0, herders, sheep)
    scheduler.update(0.05, herders, sheep)
    s = scheduler.state
    # No move beats Proposition 2 by the slack here: the herders hold, nothing is planned.
    assert (
        s.phase == Phase.REPULSION
        and 'too thin to widen or plan from' in s.reason
        and s.targets is None
    )
    assert scheduler.take_plan_request() is None
    assert any(e.kind == EventKind.SETTLING for e in s.events)
    # Repelled, the sheep moves towards the ring's middle: then the cage is widened in moves.
    settled = sheep + [0.05, 0.0]
    assert (
        config.step_slack + 0.03
        < scheduler.monitor(herders, settled).min_margin
        < config.recovery_margin
    )
    t = 0.05 + s.phase_duration
    _, widened = _widen_until_plan_request(scheduler, herders, settled, t)
    assert scheduler.monitor(widened, settled).min_margin >= config.recovery_margin
    assert any(e.kind == EventKind.WIDENING for e in s.events)
    assert any(e.kind == EventKind.CAGE_WIDENED for e in s.events)


def test_a_flock_that_does_not_settle_is_planned_for_after_max_recovery_steps_holds():
    herders, sheep = _ring_off_centre(0.279)
    config = MissionConfig(safety_margin=0.01, recovery_margin=0.1, max_recovery_steps=3)
    scheduler = MissionScheduler(MAP, len(herders), config)
    scheduler.start()
    holds, t = 0, 0.0
    for _ in range(10):
        scheduler.update(t, herders, sheep)
        if scheduler.take_plan_request() is not None:
            break
        if 'too thin to widen or plan from' in scheduler.state.reason:
            holds += 1
        t += max(scheduler.state.phase_duration, 0.05)
    else:
        raise AssertionError('no plan request')
    assert holds == config.max_recovery_steps
    # The streak of holds is one event in the mission log, not one per hold.
    assert sum(e.kind == EventKind.SETTLING for e in scheduler.state.events) == 1
    # Nothing moved: the log says so rather than that the cage was widened.
    kinds = [e.kind for e in scheduler.state.events]
    assert EventKind.CAGE_WIDENED not in kinds and EventKind.NOT_WIDENED in kinds
    (ended,) = [e for e in scheduler.state.events if e.kind == EventKind.NOT_WIDENED]
    assert f'no widening move in {config.max_recovery_steps} holds' in ended.text


def _shift_path(herders, sheep, step):
    """Return a hand-made plan that shifts the ring by ``step`` [m] in x twice."""
    path = np.stack([herders, herders + [step, 0.0], herders + [2 * step, 0.0]])
    return PlanResult(True, '', configurations=path, sheep=np.stack([sheep] * 3))


def _stepping_off_centre(offset, step, horizon_replans=0):
    """
    Return a scheduler herding the ring of ``_ring_off_centre(offset)`` along _shift_path.

    The first HERDING phase is begun (with horizon_replans 0: partial steps at once).
    """
    herders, sheep = _ring_off_centre(offset)
    scheduler = MissionScheduler(
        MAP,
        len(herders),
        MissionConfig(safety_margin=0.01, recovery_margin=0.0, horizon_replans=horizon_replans),
    )
    scheduler.start()
    scheduler.update(0.0, herders, sheep)
    scheduler.update(0.05, herders, sheep)
    assert scheduler.take_plan_request() is not None
    scheduler.accept_plan(_shift_path(herders, sheep, step), 0.1)
    scheduler.update(0.2, herders, sheep)
    return scheduler, herders, sheep


def test_a_step_safe_only_in_part_is_planned_anew_from_the_measured_state_a_few_times():
    # Margin 0.10 m: a 4 cm step is safe only in part. Rather than take the part, the
    # scheduler asks for a new path from the measured state (a receding horizon), without
    # counting it as a stall; after horizon_replans of them in a row, it takes the part.
    scheduler, herders, sheep = _stepping_off_centre(0.20, 0.04, horizon_replans=2)
    s, t = scheduler.state, 0.2
    for k in (1, 2):
        assert s.phase == Phase.HOLDING and 're-planning from the measured state' in s.reason
        assert s.horizon_replans == k and s.replans == 0
        t += 0.05
        scheduler.update(t, herders, sheep)
        request = scheduler.take_plan_request()
        assert (
            request is not None
            and np.array_equal(request[0], herders)
            and np.array_equal(request[1], sheep)
        )
        assert s.plans_requested == k + 1
        scheduler.accept_plan(_shift_path(herders, sheep, 0.04), t)
        t += 0.05
        scheduler.update(t, herders, sheep)
    partial = re.search(r'\(([0-9.]+) of it', s.reason)
    assert s.phase == Phase.HERDING and partial and 0.25 <= float(partial.group(1)) < 1, s.reason
    assert sum(e.kind == EventKind.HORIZON_REPLAN for e in s.events) == 2 and s.replans == 0


@pytest.mark.parametrize('herders_follow', [False, True])
def test_partial_steps_the_herders_do_not_follow_end_in_a_re_plan(herders_follow):
    # Margin 0.10 m: a 4 cm step is unsafe, part of it safe. Herders that stay where they
    # are (inside their controllers' arrival tolerance of a short move, or blocked) would
    # be sent the same partial step for ever.
    scheduler, c, sheep = _stepping_off_centre(0.20, 0.04)
    s, t = scheduler.state, 0.2
    partial = re.search(r'\(([0-9.]+) of it', s.reason)
    assert s.phase == Phase.HERDING and partial and 0.25 <= float(partial.group(1)) < 1, s.reason
    for _ in range(20):
        if s.phase == Phase.HERDING and herders_follow:
            c = s.targets.copy()
        t += max(s.phase_duration, 0.05)
        scheduler.update(t, c, sheep)
        if 're-planning' in s.reason:
            break
    if herders_follow:  # step 1 is taken in part steps (step 2 is unsafe whole)
        assert s.path_index >= 1 and not any(
            e.kind == EventKind.PARTIAL_STEPS_NOT_FOLLOWED for e in s.events
        )
    else:
        assert s.path_index == 0 and s.replans == 1
        assert (
            f'did not follow {scheduler.config.max_holds + 1} partial moves of step 1' in s.reason
        )


def test_a_part_of_a_step_too_short_for_the_herders_to_follow_is_a_hold_not_a_herding_phase():
    # Margin 0.0225 m, 2.5 mm above the step slack: of a 3 mm step only 0.8 mm is safe,
    # within the controllers' arrival tolerance. A herding phase for it would leave the
    # herders standing and let the sheep roam; the herders hold instead, then re-plan.
    scheduler, herders, sheep = _stepping_off_centre(0.2775, 0.003)
    s, t = scheduler.state, 0.2
    assert s.phase == Phase.REPULSION and 'holding: step 1 unsafe' in s.reason, s.reason
    for _ in range(scheduler.config.max_holds - 1):  # the first hold was the first of them
        t += s.phase_duration + 0.01
        scheduler.update(t, herders, sheep)
        assert s.phase == Phase.REPULSION and s.steps == 0
    t += s.phase_duration + 0.01
    scheduler.update(t, herders, sheep)
    assert s.replans == 1 and 'too short for the herders to follow' in s.reason, s.reason


def test_the_widening_reserve_is_kept_only_where_the_cage_has_room_above_it():
    config = MissionConfig(safety_margin=0.01, max_recovery_steps=0)  # no widening: plan at once
    for offset, slack in ((0.10, config.path_slack), (0.273, config.step_slack)):
        herders, sheep = _ring_off_centre(offset)
        scheduler = MissionScheduler(MAP, len(herders), config)
        scheduler.start()
        scheduler.update(0.0, herders, sheep)
        scheduler.update(0.05, herders, sheep)
        assert scheduler.take_plan_request() is not None
        # 20 cm of margin keeps the reserve for later widening; 2.7 cm, below it, would
        # leave the path no step at all: that path plans and steps with step_slack alone.
        assert scheduler.plan_slack == slack
        assert any(e.kind == EventKind.SLACK_ONLY for e in scheduler.state.events) == (
            slack < config.path_slack
        )


def test_a_failed_herder_the_cage_no_longer_needs_is_left_behind_as_an_obstacle():
    # Four herders round the flock cage it alone; herder 4 failed farther out.
    sheep = MAP.start_sheep
    a = 2 * np.pi * np.arange(4) / 4 + np.pi / 4
    herders = np.vstack([sheep[0] + 0.6 * np.c_[np.cos(a), np.sin(a)], sheep[0] + [0.0, 0.95]])
    scheduler = _herding_with(herders, sheep)
    scheduler.declare_failed(4, 0.3, 'declared failed', position=herders[4])
    assert scheduler.members(herders) == [0, 1, 2, 3, 4]
    scheduler.update(0.35, herders, sheep)
    scheduler.update(0.4, herders, sheep)
    members, flock, fixed = scheduler.take_plan_request()
    assert fixed.tolist() == [False] * 4 + [True]
    # The others cage alone already: the planner's release path has no steps ...
    planner = CagingPlanner(MAP, PlannerConfig(min_margin=0.1, step_slack=0.02))
    release = planner.plan(members, flock, fixed, release_fixed=True)
    assert release.success and release.releases_fixed and release.steps == 0
    scheduler.accept_plan(release, 0.45)
    scheduler.update(0.5, herders, sheep)
    scheduler.update(0.55, herders, sheep)
    # ... and herder 4 leaves the cage.
    assert any(e.kind == EventKind.LEFT_BEHIND and e.herder == 4 for e in scheduler.state.events)
    members, flock, fixed = scheduler.take_plan_request()
    assert np.allclose(members, herders[:4]) and not fixed.any()
    # The planner keeps the others clear of it.
    assert not scheduler.planning_map.workspace.points_free(herders[4:5] + [0.0, 0.1]).any()
    assert MAP.workspace.points_free(herders[4:5] + [0.0, 0.1]).all()


def test_with_fewer_than_three_herders_left_the_mission_holds_and_says_why():
    herders, sheep = MAP.start_herders, MAP.start_sheep  # four herders
    scheduler = _herding_with(herders, sheep)
    scheduler.declare_failed(0, 0.3, 'declared failed')
    assert scheduler.state.phase == Phase.HOLDING or scheduler.state.phase == Phase.ACQUIRING
    scheduler.declare_failed(1, 0.4, 'declared failed')
    s = scheduler.state
    assert s.finished and not s.success and s.phase == Phase.HOLDING
    assert 'only 2 herders' in s.reason
