"""
The mission as a sequence of phases, driven by measured positions (no ROS).

    wait for poses -> acquire a cage -> plan -> (HERDING step, REPULSION) ... -> DONE

One handler per stage (mission_state.Stage): ACQUIRE keeps the measured cage or drives
to a new one (acquisition_choice.py); ACQUIRING verifies it on arrival; PLAN widens a
worn cage (margin_recovery.py), then asks for a caging path (PLANNING: HOLDING while the
node's background planner runs); STEP sends each path step, or the part of it that
Proposition 2 allows for the measured herders and sheep (step_timing.py), as a HERDING
phase, then a REPULSION phase of t_R = ratio * T with the herders still. Failed herders:
team_membership.py. docs/design.md tells the whole story (holds, re-plans, the receding
horizon, cage loss), with each rule's reason.

``sequence`` numbers the phase commands (waypoints belong to the phase of the same
number); every step is a :class:`MissionEvent` in ``state.events``. Metres, seconds.
"""

from __future__ import annotations

from herding_common.phase import Phase
from herding_planner.caging.cage_verification import CageReport, verify_cage
from herding_planner.mission.acquisition_choice import choose_acquisition
from herding_planner.mission.cage_monitor import CageMonitor, reindexed
from herding_planner.mission.margin_recovery import next_widening
from herding_planner.mission.mission_state import (
    EventKind,
    MIN_PROGRESS,
    MissionConfig,
    MissionEvent,
    MissionState,
    PLANNING_ROOM,
    Stage,
)
from herding_planner.mission.step_timing import arrived, choose_step, PartialStepWatch
from herding_planner.mission.team_membership import TeamMembership
from herding_planner.planning.maps import HerdingMap, with_robot_obstacles
from herding_planner.planning.rrt_caging_planner import PlanResult
import numpy as np


class MissionScheduler:
    def __init__(
        self, herding_map: HerdingMap, n_herders: int, config: MissionConfig | None = None
    ):
        config = config or MissionConfig()
        if n_herders < 3:
            raise ValueError(f'a cage needs at least 3 herders, got {n_herders}')
        self.map = herding_map
        self.config = config
        self.monitor_ = CageMonitor()
        self.state = MissionState()
        self._stage = Stage.IDLE
        self._plan: PlanResult | None = None
        self._plan_request = None
        # The slack the requested path and its steps must beat Proposition 2 by [m]:
        # path_slack, or step_slack where moves cannot widen the cage into the reserve.
        self.plan_slack = config.path_slack
        self._held_positions: np.ndarray | None = None
        self.team = TeamMembership(n_herders, config.standing_tolerance)
        self._members: list[int] = []  # the herders (rows) of the current plan
        self._reforming = False  # after a failure: keep any cage that still holds
        self._sheep_age = 0.0  # [s] of the sheep poses of the last update
        self._widening_held = False  # the last widening action was a hold, not a move
        self._partial_steps = PartialStepWatch(config.max_holds)
        # One handler per stage that acts on measurements (update); the others wait.
        self._handlers = {
            Stage.ACQUIRE: self._acquire,
            Stage.ACQUIRING: self._check_acquired,
            Stage.PLAN: self._plan_stage,
            Stage.STEP: self._next_phase,
        }

    @property
    def active(self) -> bool:
        return self._stage not in (Stage.IDLE, Stage.FINISHED)

    def start(self, herding_map: HerdingMap | None = None) -> None:
        """Begin a mission (optionally on a map with another goal) from the next measurement."""
        if self.active:
            raise RuntimeError('a mission is already running')
        if herding_map is not None:
            self.map = herding_map
        self.monitor_.reset()
        self.state = MissionState(sequence=self.state.sequence)
        self._stage = Stage.ACQUIRE
        self._plan = None
        self._set(Phase.HOLDING, 0.0, 'starting: waiting for the first measurement', 0.0)

    def stop(self, now: float, reason: str) -> None:
        """End the mission where it is; the herders hold still."""
        if self.active:
            self._finish(now, False, reason)

    @property
    def plan(self) -> PlanResult | None:
        """Get the caging path being followed (or last followed), or None before the first."""
        return self._plan

    @property
    def awaiting_plan(self) -> bool:
        """Get whether a plan has been asked for and not yet accepted."""
        return self._stage == Stage.PLANNING or self._plan_request is not None

    def take_plan_request(self):
        """
        (herders (k, 2), sheep (m, 2), fixed (k,)) to plan from, once, when a plan is wanted.

        The cage's members, ``fixed`` marking failed herders standing in it.
        """
        request, self._plan_request = self._plan_request, None
        return request

    def accept_plan(self, result: PlanResult, now: float) -> None:
        if self._stage != Stage.PLANNING:
            return
        self.state.clear_widenings()
        if result.success:  # no step may be needed: in the goal, or a release already done
            self._plan = result
            self.state.path_index, self.state.path_length = 0, result.steps
            self._stage = Stage.STEP
            if result.steps > 0:
                self._partial_steps.reset()
                what = (
                    f'partial plan (no path to the goal in this attempt): {result.steps} steps '
                    'taking the flock '
                    f'{result.flock_progress:.2f} of {result.path_length:.2f} m along its path'
                    if result.partial
                    else f'plan: {result.steps} steps'
                )
                self._event(now, EventKind.PLAN_READY, f'{what} in {result.planning_time:.2f} s')
                self._set(
                    Phase.REPULSION, 0.0, 'plan ready', now
                )  # ends at once: the next update starts step 1
        else:
            self.state.replans += 1
            self.state.replans_in_a_row += 1
            self._event(now, EventKind.PLANNING_FAILED, f'planning failed: {result.reason}')
            if result.unreachable:
                self._finish(now, False, result.reason)
            elif self.state.replans_in_a_row > self.config.max_replans:
                self._finish(
                    now,
                    False,
                    f'no caging path after {self.state.replans_in_a_row} attempts in a row: '
                    f'{result.reason}',
                )
            else:  # the flock settles away from the herders before the next attempt
                self._stage = Stage.PLAN
                self._set(
                    Phase.REPULSION,
                    self.config.hold_time,
                    f'planning failed, holding: {result.reason}',
                    now,
                )

    @property
    def failed(self) -> set[int]:
        return self.team.failed

    @property
    def available(self) -> list[int]:
        """Get the indices of the herders not declared failed."""
        return self.team.available

    def members(self, herders) -> list[int]:
        """
        Return the herders that make the cage (team_membership.py).

        A failed herder that stood in the cage and has moved or been lost sends the mission
        back to acquisition.
        """
        for i in self.team.moved(herders):
            self._event(
                self.state.phase_start,
                EventKind.STANDING_HERDER_MOVED,
                f'failed herder {i} no longer stands where it failed: the cage no longer counts '
                'on it',
                i,
            )
            if self.active and i in self._members:
                self._reforming = True
                self._stage = Stage.ACQUIRE
                self._set(
                    Phase.HOLDING,
                    0.0,
                    f'failed herder {i} moved or was lost: re-forming',
                    self.state.phase_start,
                )
        return self.team.members()

    @property
    def planning_map(self) -> HerdingMap:
        """Get the map to plan on: failed herders left behind are obstacles."""
        return with_robot_obstacles(self.map, list(self.team.left_behind.values()))

    def monitor(self, herders, sheep) -> CageReport:
        """
        Return the live monitor.

        Verify with the measured positions of the cage's members (and keep the mission's
        score). Chains index all herders.
        """
        members = self.members(herders)
        report = self.monitor_.check(np.asarray(herders)[members], sheep)
        return reindexed(report, members)

    def declare_failed(self, herder: int, now: float, why: str, position=None) -> None:
        """
        Take a herder out of the team (see the module doc).

        ``position``: where it stands now, if measured; it then stays in the cage as a
        fixed member.
        """
        if not self.team.fail(herder, position):
            return
        self._reforming = True
        self._event(
            now,
            EventKind.HERDER_FAILED,
            f'herder {herder} failed ({why}): {len(self.available)} herders left',
            herder,
        )
        if not self.active:
            return
        if len(self.available) < 3:
            self._finish(
                now,
                False,
                f'herder {herder} failed ({why}) and only {len(self.available)} herders '
                f'are left: holding the cage they still form',
            )
            return
        if self.state.team and herder not in self.state.team and herder not in self._members:
            return  # it was standing aside: the team goes on
        self._plan_request = None
        self._stage = Stage.ACQUIRE
        self._set(
            Phase.HOLDING, 0.0, f'herder {herder} failed: re-forming the cage with the others', now
        )

    def declare_recovered(self, herder: int, now: float) -> None:
        """Take a failed herder back: it may join the team at the next acquisition."""
        if self.team.recover(herder):
            self._event(
                now,
                EventKind.HERDER_RECOVERED,
                f'herder {herder} is back: it may join at the next acquisition',
                herder,
            )

    def hold_for_poses(self, now: float, why: str) -> None:
        """Poses are missing or invalid: herders hold; re-verify and re-plan once they are back."""
        if not self.active or (self.state.phase == Phase.HOLDING and self.state.reason == why):
            return
        self._event(now, EventKind.HOLDING_FOR_POSES, f'holding: {why}')
        self._set(
            Phase.HOLDING, 0.0, why, now
        )  # once they are back, the next step is checked again

    def update(
        self, now: float, herders: np.ndarray, sheep: np.ndarray, sheep_age: float = 0.0
    ) -> None:
        """
        Advance with fresh measured positions (every herder and sheep, no NaN).

        ``sheep_age``: seconds since the oldest of the sheep poses was taken.
        """
        if not self.active:
            return
        self._sheep_age = max(0.0, float(sheep_age))
        s = self.state
        if s.phase in (Phase.HERDING, Phase.ACQUIRING, Phase.REPULSION):
            report = (
                self.monitor_.last
                if self.monitor_.last is not None
                else self.monitor(herders, sheep)
            )
            if s.phase == Phase.HERDING and not report.all_caged:
                self._event(
                    now,
                    EventKind.CAGE_LOST,
                    'cage lost during a herding phase: stopping and re-acquiring',
                )
                self._stage = Stage.ACQUIRE
                self._set(Phase.HOLDING, 0.0, 'cage lost: re-acquiring', now)
                return
        early = s.phase == Phase.ACQUIRING and arrived(
            s.targets, herders, self.config.arrival_tolerance
        )
        if (
            s.phase == Phase.HERDING
            and now > s.phase_start
            and arrived(s.targets, herders, self.config.step_arrival_tolerance)
        ):
            # The herders are there: the rest of the phase would only let the sheep run
            # (an escaping flock, at the fence). The repulsion lasts ratio x what it took.
            early = True
            s.herding_duration = min(s.herding_duration, max(0.0, now - s.phase_start))
        if (s.phase_duration > 0 and now < s.phase_start + s.phase_duration and not early) or (
            s.phase_duration == 0 and s.phase not in (Phase.HOLDING, Phase.REPULSION)
        ):
            return  # the phase runs on
        self.monitor(herders, sheep)  # every phase boundary is verified
        handler = self._handlers.get(self._stage)
        if handler is not None:
            handler(now, herders, sheep)

    def _plan_stage(self, now, herders, sheep):
        """Widen a worn cage (one move or hold per call), then ask for a caging path."""
        s = self.state
        if s.phase == Phase.HERDING:  # a widening move ends: repulsion, herders still
            self._set(
                Phase.REPULSION, self.config.repulsion_ratio * s.herding_duration, 'repulsion', now
            )
            return
        self._leave_behind(now, herders, sheep)
        self._members = members = self.members(herders)
        fixed = self.team.fixed(members)
        report = verify_cage(herders[members], sheep)
        if self._widen(now, herders, sheep, members, fixed, report):
            return
        margin = report.min_margin
        if s.widening_moves:
            self._event(
                now,
                EventKind.CAGE_WIDENED,
                f'cage widened in {s.widening_moves} moves and '
                f'{s.widenings - s.widening_moves} holds to margin {margin:.3f} m',
            )
        elif s.widenings:  # every try was a hold: say so rather than "widened"
            self._event(
                now,
                EventKind.NOT_WIDENED,
                f'no widening move in {s.widenings} holds: planning from margin {margin:.3f} m',
            )
        # Keep the reserve if there is room above it; if not, no move could widen the
        # cage into it (or the widening ran out of moves) and it would only block the path.
        cfg = self.config
        self.plan_slack = (
            cfg.path_slack if margin > cfg.path_slack + PLANNING_ROOM else cfg.step_slack
        )
        if self.plan_slack < cfg.path_slack:
            self._event(
                now,
                EventKind.SLACK_ONLY,
                f'planning with step_slack alone (margin {margin:.3f} m leaves '
                f'no room above the widening reserve)',
            )
        self._plan_request = (herders[members].copy(), sheep.copy(), fixed)
        s.plans_requested += 1
        self._held_positions = herders.copy()
        self._stage = Stage.PLANNING
        self._set(Phase.HOLDING, 0.0, 'planning a caging path', now)

    def _acquire(self, now, herders, sheep):
        s = self.state
        choice = choose_acquisition(
            herders,
            sheep,
            self.members(herders),
            self.available,
            self._reforming,
            s.acquisitions,
            self.config,
            self.map,
        )
        s.acquisitions += choice.attempted
        if choice.kind == 'finish':
            self._finish(now, choice.success, choice.reason)
        elif choice.kind == 'keep':
            self._plan_from_this_cage(now, choice.event, choice.text, choice.reason)
        else:
            s.team = choice.team
            self._event(now, EventKind.ACQUIRING, choice.text)
            self._stage = Stage.ACQUIRING
            self._set(
                Phase.ACQUIRING,
                choice.arrival_time + self.config.settle_time + 1.0,
                choice.reason,
                now,
                choice.targets,
                choice.arrival_time,
            )

    def _leave_behind(self, now, herders, sheep):
        """
        Let failed herders standing in the cage leave it after a path closed it without them.

        Only if the others still cage the measured flock alone
        (rrt_caging_planner.fixed_herders_released); they stay obstacles.
        """
        if self._plan is not None and self._plan.releases_fixed:
            members = self.members(herders)
            for i in self.team.release_standing(
                herders[members], sheep, members, self.config.step_slack
            ):
                self._event(
                    now,
                    EventKind.LEFT_BEHIND,
                    f'the cage no longer needs failed herder {i}: it is left behind',
                    i,
                )

    def _plan_from_this_cage(self, now, kind: EventKind, event: str, reason: str):
        """Keep the measured cage: the available herders plan from where they stand."""
        self.state.team = tuple(self.available)
        self.state.clear_widenings()
        self._reforming = False
        self._event(now, kind, event)
        self._stage = Stage.PLAN
        self._set(Phase.HOLDING, 0.0, reason, now)

    def _widen(self, now, herders, sheep, members, fixed, report: CageReport) -> bool:
        """
        Start a widening move of a measured cage below ``recovery_margin``, or a hold.

        The move (margin_recovery.py) is a herding phase, checked like a path step; a cage
        too thin for that gets a hold. True if one was started. ``report``: the members'
        measured cage, as the caller verified it.
        """
        s, cfg = self.state, self.config
        if s.widenings >= cfg.max_recovery_steps:
            return False
        action = next_widening(
            herders[members],
            sheep,
            report,
            cfg,
            self._sheep_age,
            self.planning_map.workspace,
            movable=~fixed,
        )
        if action.kind == 'none':
            return False
        held = action.kind == 'hold'
        if (
            s.widenings == 0 or held != self._widening_held
        ):  # one event per streak of holds or of moves
            self._event(now, *action.event(report.min_margin, cfg.recovery_margin))
        self._widening_held = held
        s.widenings += 1
        if held:
            self._set(Phase.REPULSION, cfg.hold_time, f'{action.why}: holding', now)
            return True
        s.steps += 1
        s.widening_moves += 1
        targets = herders.copy()
        targets[members] = action.configuration
        self._set(
            Phase.HERDING,
            action.duration,
            f'widening the cage (margin {report.min_margin:.3f} m)',
            now,
            targets,
            action.duration,
        )
        return True

    def _check_acquired(self, now, herders, sheep):
        report = verify_cage(herders[list(self.state.team)], sheep)
        if report.all_caged:
            self._event(
                now, EventKind.CAGE_ACQUIRED, f'cage acquired (margin {report.min_margin:.3f} m)'
            )
            self.state.clear_widenings()
            self._stage = Stage.PLAN
        else:
            self._event(
                now, EventKind.ACQUISITION_FAILED, 'acquisition ended without a cage: trying again'
            )
            self._stage = Stage.ACQUIRE
        self._set(Phase.HOLDING, 0.0, 'verifying the acquired cage', now)

    def _next_phase(self, now, herders, sheep):
        s, cfg = self.state, self.config
        if s.phase == Phase.HERDING:  # a herding phase ends: repulsion, herders still
            self._set(Phase.REPULSION, cfg.repulsion_ratio * s.herding_duration, 'repulsion', now)
            return
        if self.map.contains_goal(sheep).all():
            self._finish(now, True, 'every sheep is in the goal region')
            return
        team = self._members
        c0 = herders[team]
        if s.path_index >= self._plan.steps:
            self._replan(
                now,
                'the cage has closed in front of the failed herders'
                if self._plan.releases_fixed
                else 'the partial path ended: planning on from here'
                if self._plan.partial
                else 'the path ended before the flock reached the goal',
            )
            return
        choice = choose_step(
            c0,
            self._plan.configurations[s.path_index + 1],
            sheep,
            self.plan_slack,
            cfg,
            self._sheep_age,
        )
        if choice.not_caged:
            self._event(
                now,
                EventKind.CAGE_LOST,
                f'the measured flock is not caged ({choice.not_caged}): re-acquiring',
            )
            self._stage = Stage.ACQUIRE
            self._set(Phase.HOLDING, 0.0, 'cage lost: re-acquiring', now)
            return
        if choice.configuration is None or choice.fraction < 1.0:
            s.unsafe_steps += 1
        if choice.configuration is None:
            s.holds += 1
            if s.holds > cfg.max_holds:
                self._replan(
                    now,
                    f'step {s.path_index + 1} stayed unsafe for the measured sheep '
                    f'({choice.why_unsafe})',
                )
                return
            self._set(
                Phase.REPULSION,
                self.config.hold_time,
                f'holding: step {s.path_index + 1} unsafe for the measured sheep',
                now,
            )
            return
        c1, fraction, duration = choice.configuration, choice.fraction, choice.duration
        if fraction < 1.0 and s.horizon_in_a_row < cfg.horizon_replans:
            s.horizon_in_a_row += 1
            s.horizon_replans += 1
            self._event(
                now,
                EventKind.HORIZON_REPLAN,
                f're-planning from the measured state: step {s.path_index + 1} is safe only in '
                f'part ({fraction:.2g} of it) for the measured flock',
            )
            self._plan_again(now, 're-planning from the measured state')
            return
        s.holds = 0
        if fraction < 1.0 and self._partial_steps.not_followed(s.path_index, c0):
            self._replan(
                now,
                f'the herders did not follow {self.config.max_holds + 1} partial moves of step '
                f'{s.path_index + 1} in a row (each left them within {MIN_PROGRESS * 1e3:g} mm '
                f'of where they stood)',
                EventKind.PARTIAL_STEPS_NOT_FOLLOWED,
            )
            return
        self._partial_steps.sent(s.path_index, c0, partial=fraction < 1.0)
        if fraction == 1.0:
            s.path_index += 1
            s.replans_in_a_row = s.horizon_in_a_row = 0
        targets = (
            self._held_positions.copy() if self._held_positions is not None else herders.copy()
        )
        targets[team] = c1
        s.steps += 1
        self._set(
            Phase.HERDING,
            duration,
            f'step {s.path_index}/{self._plan.steps}'
            + (
                ''
                if fraction == 1.0
                else f' ({fraction:.2g} of it: the full step is unsafe for the measured sheep)'
            ),
            now,
            targets,
            duration,
        )

    def _replan(self, now, why: str, kind: EventKind = EventKind.REPLAN):
        self.state.replans += 1
        self.state.replans_in_a_row += 1
        self._event(now, kind, f're-planning: {why}')
        if self.state.replans_in_a_row > self.config.max_replans:
            self._finish(
                now, False, f'gave up after {self.config.max_replans} re-plans in a row: {why}'
            )
            return
        self._plan_again(now, f're-planning: {why}')

    def _plan_again(self, now, reason: str):
        self.state.holds = 0
        self.state.clear_widenings()
        self._stage = Stage.PLAN
        self._set(Phase.HOLDING, 0.0, reason, now)

    def _finish(self, now, success: bool, reason: str):
        s = self.state
        s.finished, s.success = True, success
        self._stage = Stage.FINISHED
        self._event(
            now,
            EventKind.FINISHED,
            ('mission complete: ' if success else 'mission failed: ') + reason,
        )
        self._set(Phase.DONE if success else Phase.HOLDING, 0.0, reason, now)

    def _set(self, phase, duration, reason, now, targets=None, herding_duration=0.0):
        s = self.state
        s.phase, s.phase_duration, s.reason, s.phase_start = phase, duration, reason, now
        s.targets = None if targets is None else np.asarray(targets, dtype=float)
        s.herding_duration = (
            herding_duration if phase in (Phase.HERDING, Phase.ACQUIRING) else s.herding_duration
        )
        s.sequence += 1

    def _event(self, now, kind: EventKind, text: str, herder: int | None = None):
        self.state.events.append(MissionEvent(now, kind, text, herder))
