"""The mission as a sequence of phases, driven by measured positions (no ROS).

    wait for poses -> acquire a cage -> plan -> (HERDING step, REPULSION) ... -> DONE

* Acquisition: if the measured herders already cage every sheep with margin >= d_CSM
  the cage is taken as acquired; otherwise Algorithm 1 (smallest cage) or 2 (fewest
  herders) gives targets, the team drives there (ACQUIRING), and the cage is verified
  again on arrival. Herders left out of the team hold their positions.
* Widening (before each planning attempt): a measured cage below ``recovery_margin``
  is first reshaped in place, one herding phase at a time, each move checked like a
  path step (below) and followed by repulsion, until it is that wide, or no small move
  widens it, or after ``max_recovery_steps`` (margin_recovery.py): the planner's steps
  are bounded by the margin, so from a worn cage the path would creep, or could not
  leave the start at all. A cage too thin for any move and for the planner (margin
  within ``PLANNING_ROOM`` of the step slack) holds for a repulsion phase instead, for
  the flock to settle away from the herders; these holds count towards
  ``max_recovery_steps`` too.
* Planning (HOLDING while it runs): the RRT caging planner from the measured state.
  The node runs it in the background (:meth:`take_plan_request` / :meth:`accept_plan`).
* Each step k -> k+1 of the path is checked *for the measured sheep and herders* with
  Proposition 2 (safe_moves.check_move). If safe, HERDING lasts
  T = min(eps_r / v_r + settle, eps_r / v_r + 0.9 (T_max - eps_r / v_r)), strictly
  inside the safe window, then REPULSION lasts t_R = ratio * T with the herders still.
  A step must beat the bound by ``step_slack`` (command latency) plus
  ``widening_reserve`` (kept for widening moves, which need only the slack; a path
  planned from a cage with no room above the reserve uses step_slack alone): T_max is
  the longest T with margin - 2 eps_r - v_s (age + T) > that, where ``age`` is how old
  the oldest sheep pose is: a sheep may have wandered since it was measured, so on a
  loaded machine, where poses reach the planner late, the steps get shorter.
  If not, a shorter move toward the same cage is tried (half, quarter); if none is
  safe the herders hold for a repulsion phase (the flock settles away from them), and
  after ``max_holds`` holds in a row the path is re-planned from the measured state.
  So it is when the herders do not follow the shorter moves (they stand within their
  controllers' arrival tolerance of the target, or are blocked): after ``max_holds``
  partial moves of one step in a row that left every herder within ``MIN_PROGRESS``
  of where it stood, the step counts as one that stayed unsafe (the same partial move
  would otherwise be commanded for ever).
  After ``max_replans`` re-plans and failed attempts in a row (no full path step in
  between) the mission gives up.
* The live monitor (:meth:`monitor`, called at a fixed rate and at every phase
  boundary) verifies the cage with the measured positions; a lost cage stops the
  herders and sends the mission back to acquisition.
* DONE when every measured sheep is in the goal region.
* A herder declared failed (its bridge fell silent, or a user said so) leaves the
  team, and the others stop. A failed herder that stands still where it failed (a
  stopped robot is still a robot the sheep shy away from) stays in the cage as a fixed
  member, until it moves more than ``standing_tolerance`` or its pose is lost. The
  team then re-forms from the measured state (paper section 10.5): if the cage's
  members still cage the flock with a margin above ``step_slack``, by planning from
  that cage (the planner moves the others, around any fixed member, first only until
  they cage the flock without it: then it is left behind, out of the cage and an
  obstacle in :attr:`planning_map`), since the paper's re-acquisition would open the
  cage while the herders regroup; otherwise by
  acquisition with the remaining herders, as at the start. With fewer than three
  herders left the herders hold still (the sheep settle in repulsion) and the mission
  ends with the reason.

``sequence`` numbers the phase commands: waypoints belong to the phase of the same
number. Metres, seconds, metres per second.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from herding_common.phase import Phase
from herding_planner.caging.cage_acquisition import AcquisitionProblem, acquire_fewest_herders, acquire_smallest_cage
from herding_planner.caging.cage_verification import CageReport, verify_cage
from herding_planner.caging.points import non_negative, positive
from herding_planner.caging.safe_moves import check_move
from herding_planner.mission.cage_monitor import CageMonitor
from herding_planner.mission.margin_recovery import MIN_GAIN, widening_move
from herding_planner.planning.maps import HerdingMap, with_robot_obstacles
from herding_planner.planning.rrt_caging_planner import PlanResult, fixed_herders_released

ACQUISITION_MODES = ("smallest_cage", "fewest_herders")
# A start must beat the planner's slack by this much [m] for the planner's first steps to be
# longer than its node spacing (a thousandth of a 1.5 m formation) and the search to start.
PLANNING_ROOM = 0.002
# A partial step after which no herder has moved this far [m] (well above mocap noise)
# was not followed.
MIN_PROGRESS = 0.001


@dataclass(frozen=True)
class MissionConfig:
    herder_speed: float = 0.2          # v_r [m/s]
    sheep_speed: float = 0.08          # v_s [m/s]
    repulsion_ratio: float = 1.0       # t_R / t_H
    safety_margin: float = 0.15        # d_CSM of the acquisition [m]
    acquisition: str = "smallest_cage"
    settle_time: float = 0.3           # herding time beyond eps_r / v_r, for the controllers to arrive [s]
    arrival_tolerance: float = 0.03    # acquisition ends when every herder is this close [m]
    max_holds: int = 2                 # holds in a row before re-planning
    # Re-plans and failed planning attempts in a row, with no full path step in between,
    # before the mission gives up (a mission that keeps advancing may re-plan more often).
    max_replans: int = 20
    max_acquisitions: int = 5
    # A step must beat Proposition 2 by this much [m]: poses are some tens of ms old when
    # the step is checked, and commands take as long to act; in that time a sheep in
    # repulsion (up to v_R = 0.2 m/s) covers about this far.
    step_slack: float = 0.02
    standing_tolerance: float = 0.05   # a failed herder farther than this from where it failed has moved [m]
    # A cage measured below this margin is widened in place before planning [m]; 0 = never.
    # Well below the planner's min_cage_margin: a start below that is the planner's floor
    # for the whole path, and a cage widened to it could not squeeze through a passage.
    recovery_margin: float = 0.06
    max_recovery_steps: int = 40       # widening moves before one planning attempt, at most
    # Path steps (and the planner's) beat Proposition 2 by step_slack + widening_reserve [m];
    # widening moves by step_slack alone. A path step may wear the measured cage down to its
    # slack; one worn down to step_slack could not be widened at all (no move is allowed).
    widening_reserve: float = 0.01

    @property
    def path_slack(self) -> float:
        """What a path step must beat Proposition 2 by [m]."""
        return self.step_slack + self.widening_reserve

    def __post_init__(self):
        positive(self.herder_speed, "herder_speed")
        positive(self.sheep_speed, "sheep_speed")
        positive(self.repulsion_ratio, "repulsion_ratio (t_R/t_H)")
        positive(self.safety_margin, "safety_margin")
        non_negative(self.settle_time, "settle_time")
        non_negative(self.step_slack, "step_slack")
        non_negative(self.recovery_margin, "recovery_margin")
        non_negative(self.widening_reserve, "widening_reserve")
        positive(self.arrival_tolerance, "arrival_tolerance")
        if self.acquisition not in ACQUISITION_MODES:
            raise ValueError(f"acquisition must be one of {ACQUISITION_MODES}, got {self.acquisition!r}")
        if self.max_holds < 1 or self.max_replans < 0 or self.max_acquisitions < 1 or self.max_recovery_steps < 0:
            raise ValueError("max_holds and max_acquisitions must be >= 1, max_replans and max_recovery_steps >= 0")


@dataclass
class MissionState:
    phase: Phase = Phase.IDLE
    sequence: int = 0
    reason: str = "waiting for a mission"
    phase_start: float = 0.0
    phase_duration: float = 0.0            # 0: until further notice [s]
    targets: np.ndarray | None = None      # (n, 2) waypoints of every herder, in moving phases
    herding_duration: float = 0.0
    path_index: int = 0
    path_length: int = 0
    replans: int = 0                        # in the whole mission
    replans_in_a_row: int = 0               # since the last full path step
    acquisitions: int = 0
    holds: int = 0
    widenings: int = 0                      # widening moves and holds before this planning attempt
    steps: int = 0                          # herding phases executed (path steps and widening moves)
    finished: bool = False
    success: bool = False
    team: tuple[int, ...] = ()
    events: list[str] = field(default_factory=list)


class MissionScheduler:
    def __init__(self, herding_map: HerdingMap, n_herders: int, config: MissionConfig = MissionConfig()):
        if n_herders < 3:
            raise ValueError(f"a cage needs at least 3 herders, got {n_herders}")
        self.map = herding_map
        self.n = n_herders
        self.config = config
        self.monitor_ = CageMonitor()
        self.state = MissionState()
        self._stage = "idle"
        self._plan: PlanResult | None = None
        self._plan_request = None
        # The slack the requested path and its steps must beat Proposition 2 by [m]:
        # path_slack, or step_slack where moves cannot widen the cage into the reserve.
        self.plan_slack = config.path_slack
        self._held_positions: np.ndarray | None = None
        self.failed: set[int] = set()
        self.standing: dict[int, np.ndarray] = {}    # failed herders still in the cage -> where they stand
        self.left_behind: dict[int, np.ndarray] = {}  # failed herders the cage no longer needs -> where
        self._members: list[int] = []                 # the herders (rows) of the current plan
        self._reforming = False                       # after a failure: keep any cage that still holds
        self._sheep_age = 0.0                         # [s] of the sheep poses of the last update
        self._widening_held = False                   # the last widening action was a hold, not a move
        # The last partial step: (path index, the team's measured positions when it was sent).
        self._partial_from: tuple[int, np.ndarray] | None = None
        self._unfollowed = 0                          # partial steps in a row the herders did not follow

    # ------------------------------------------------------------------ control

    @property
    def active(self) -> bool:
        return self._stage not in ("idle", "finished")

    def start(self, herding_map: HerdingMap | None = None) -> None:
        """Begin a mission (optionally on a map with another goal) from the next measurement."""
        if self.active:
            raise RuntimeError("a mission is already running")
        if herding_map is not None:
            self.map = herding_map
        self.monitor_.reset()
        self.state = MissionState(sequence=self.state.sequence)
        self._stage = "acquire"
        self._plan = None
        self._set(Phase.HOLDING, 0.0, "starting: waiting for the first measurement", 0.0)

    def stop(self, now: float, reason: str) -> None:
        """End the mission where it is; the herders hold still."""
        if self.active:
            self._finish(now, False, reason)

    @property
    def awaiting_plan(self) -> bool:
        """A plan has been asked for and not yet accepted."""
        return self._stage == "planning" or self._plan_request is not None

    def take_plan_request(self):
        """(herders (k, 2), sheep (m, 2), fixed (k,)) to plan from, once, when a plan is
        wanted: the cage's members, ``fixed`` marking failed herders standing in it."""
        request, self._plan_request = self._plan_request, None
        return request

    def accept_plan(self, result: PlanResult, now: float) -> None:
        if self._stage != "planning":
            return
        self.state.widenings = 0
        if result.success and result.steps > 0:
            self._plan = result
            self.state.path_index, self.state.path_length = 0, result.steps
            self._partial_from, self._unfollowed = None, 0
            self._event(now, f"plan: {result.steps} steps in {result.planning_time:.2f} s")
            self._stage = "step"
            self._set(Phase.REPULSION, 0.0, "plan ready", now)   # ends at once: the next update starts step 1
        elif result.success:        # no step needed (in the goal, or a release already done)
            self._plan = result
            self.state.path_index, self.state.path_length = 0, 0
            self._stage = "step"
        else:
            self.state.replans += 1
            self.state.replans_in_a_row += 1
            self._event(now, f"planning failed: {result.reason}")
            if result.unreachable:
                self._finish(now, False, result.reason)
            elif self.state.replans_in_a_row > self.config.max_replans:
                self._finish(now, False, f"no caging path after {self.state.replans_in_a_row} attempts in a row: "
                                         f"{result.reason}")
            else:   # the flock settles away from the herders before the next attempt
                self._stage = "plan"
                self._set(Phase.REPULSION, self._hold_time, f"planning failed, holding: {result.reason}", now)

    @property
    def available(self) -> list[int]:
        """Indices of the herders not declared failed."""
        return [i for i in range(self.n) if i not in self.failed]

    def members(self, herders) -> list[int]:
        """The herders that make the cage: the available ones and the failed ones still
        standing where they failed (``herders``: measured, NaN rows where missing)."""
        herders = np.asarray(herders, dtype=float)
        for i, where in list(self.left_behind.items()):
            if not self._stands_at(herders[i], where):
                del self.left_behind[i]    # no longer known where it is: no obstacle for the planner
        for i, where in list(self.standing.items()):
            if not self._stands_at(herders[i], where):
                del self.standing[i]
                self._event(self.state.phase_start, f"failed herder {i} no longer stands where it failed: "
                                                    f"the cage no longer counts on it")
                if self.active and i in self._members:
                    self._reforming = True
                    self._stage = "acquire"
                    self._set(Phase.HOLDING, 0.0, f"failed herder {i} moved or was lost: re-forming",
                              self.state.phase_start)
        return sorted(set(self.available) | set(self.standing))

    def _stands_at(self, measured, where) -> bool:
        """A failed herder is still seen where it stopped."""
        return bool(np.all(np.isfinite(measured)) and np.hypot(*(measured - where)) <= self.config.standing_tolerance)

    @property
    def planning_map(self) -> HerdingMap:
        """The map to plan on: failed herders left behind are obstacles."""
        return with_robot_obstacles(self.map, list(self.left_behind.values()))

    def monitor(self, herders, sheep) -> CageReport:
        """The live monitor: verify with the measured positions of the cage's members
        (and keep the mission's score). Chains index all herders."""
        members = self.members(herders)
        report = self.monitor_.check(np.asarray(herders)[members], sheep)
        return _reindexed(report, members)

    def declare_failed(self, herder: int, now: float, why: str, position=None) -> None:
        """Take a herder out of the team (see the module doc). ``position``: where it
        stands now, if measured; it then stays in the cage as a fixed member."""
        if not 0 <= herder < self.n:
            raise ValueError(f"no herder {herder} (the team has {self.n})")
        if herder in self.failed:
            return
        self.failed.add(herder)
        self._reforming = True
        if position is not None and np.all(np.isfinite(position)):
            self.standing[herder] = np.asarray(position, dtype=float).copy()
        self._event(now, f"herder {herder} failed ({why}): {len(self.available)} herders left")
        if not self.active:
            return
        if len(self.available) < 3:
            self._finish(now, False, f"herder {herder} failed ({why}) and only {len(self.available)} herders "
                                     f"are left: holding the cage they still form")
            return
        if self.state.team and herder not in self.state.team and herder not in self._members:
            return          # it was standing aside: the team goes on
        self._plan_request = None
        self._stage = "acquire"
        self._set(Phase.HOLDING, 0.0, f"herder {herder} failed: re-forming the cage with the others", now)

    def declare_recovered(self, herder: int, now: float) -> None:
        """A failed herder is back: it may join the team at the next acquisition."""
        if herder in self.failed:
            self.failed.discard(herder)
            self.standing.pop(herder, None)
            self.left_behind.pop(herder, None)
            self._event(now, f"herder {herder} is back: it may join at the next acquisition")

    def hold_for_poses(self, now: float, why: str) -> None:
        """Poses are missing or invalid: herders hold; re-verify and re-plan once they are back."""
        if not self.active or (self.state.phase == Phase.HOLDING and self.state.reason == why):
            return
        self._event(now, f"holding: {why}")
        # Once they are back, the next step is checked against the measured state again
        # (a lost cage sends the mission back to acquisition, an unsafe step to a re-plan).
        self._set(Phase.HOLDING, 0.0, why, now)

    def update(self, now: float, herders: np.ndarray, sheep: np.ndarray, sheep_age: float = 0.0) -> None:
        """Advance with fresh measured positions (every herder and sheep, no NaN);
        ``sheep_age``: seconds since the oldest of the sheep poses was taken."""
        if not self.active:
            return
        self._sheep_age = max(0.0, float(sheep_age))
        s = self.state
        if s.phase in (Phase.HERDING, Phase.ACQUIRING, Phase.REPULSION):
            report = self.monitor_.last if self.monitor_.last is not None else self.monitor(herders, sheep)
            if s.phase == Phase.HERDING and not report.all_caged:
                self._event(now, "cage lost during a herding phase: stopping and re-acquiring")
                self._stage = "acquire"
                self._set(Phase.HOLDING, 0.0, "cage lost: re-acquiring", now)
                return
        if s.phase_duration > 0 and now < s.phase_start + s.phase_duration and not self._arrived(herders):
            return
        if s.phase_duration == 0 and s.phase not in (Phase.HOLDING, Phase.REPULSION):
            return
        self.monitor(herders, sheep)     # every phase boundary is verified
        if self._stage == "acquire":
            self._acquire(now, herders, sheep)
        elif self._stage == "acquiring":
            self._check_acquired(now, herders, sheep)
        elif self._stage == "plan":
            if s.phase == Phase.HERDING:    # a widening move ends: repulsion, herders still
                self._set(Phase.REPULSION, self.config.repulsion_ratio * s.herding_duration, "repulsion", now)
                return
            self._leave_behind(now, herders, sheep)
            self._members = members = self.members(herders)
            fixed = self._fixed(members)
            report = verify_cage(herders[members], sheep)
            if self._widen(now, herders, sheep, members, fixed, report):
                return
            margin = report.min_margin
            if s.widenings:
                self._event(now, f"cage widened in {s.widenings} moves and holds to margin {margin:.3f} m")
            # Keep the reserve if there is room above it; if not, no move could widen the
            # cage into it (or the widening ran out of moves) and it would only block the path.
            cfg = self.config
            self.plan_slack = cfg.path_slack if margin > cfg.path_slack + PLANNING_ROOM else cfg.step_slack
            if self.plan_slack < cfg.path_slack:
                self._event(now, f"planning with step_slack alone (margin {margin:.3f} m leaves no room above "
                                 f"the widening reserve)")
            self._plan_request = (herders[members].copy(), sheep.copy(), fixed)
            self._held_positions = herders.copy()
            self._stage = "planning"
            self._set(Phase.HOLDING, 0.0, "planning a caging path", now)
        elif self._stage == "step":
            self._next_phase(now, herders, sheep)

    @property
    def _hold_time(self) -> float:
        """A repulsion phase with the herders still, for the flock to settle [s]."""
        return self.config.repulsion_ratio * max(self.config.settle_time, 0.5)

    def _arrived(self, herders) -> bool:
        """Acquisition ends early once every herder is at its target."""
        s = self.state
        if s.phase != Phase.ACQUIRING or s.targets is None:
            return False
        return bool(np.all(np.hypot(*(s.targets - herders).T) <= self.config.arrival_tolerance))

    # ------------------------------------------------------------------ stages

    def _acquire(self, now, herders, sheep):
        s, cfg = self.state, self.config
        if self.map.contains_goal(sheep).all():
            self._finish(now, True, "every sheep is in the goal region")
            return
        available, members = self.available, self.members(herders)
        report = verify_cage(herders[members], sheep)
        if report.all_caged and self._reforming and report.min_margin > cfg.step_slack:
            # Re-forming after a failure: acquisition would open the cage while the herders
            # regroup; the planner reshapes the one that still holds instead.
            self._plan_from_this_cage(now, f"re-forming from the cage that still holds "
                                           f"(margin {report.min_margin:.3f} m)", "re-forming the cage by planning")
            return
        if report.all_caged and report.min_margin >= cfg.safety_margin:
            self._plan_from_this_cage(now, f"already caged (margin {report.min_margin:.3f} m >= d_CSM "
                                           f"{cfg.safety_margin} m)", "cage acquired")
            return
        s.acquisitions += 1
        if s.acquisitions > cfg.max_acquisitions:
            self._finish(now, False, f"cage not acquired after {cfg.max_acquisitions} attempts")
            return
        problem = AcquisitionProblem(herders[available], sheep, cfg.sheep_speed, cfg.herder_speed,
                                     cfg.safety_margin, self.map.workspace)
        plan = (acquire_smallest_cage(problem) if cfg.acquisition == "smallest_cage"
                else acquire_fewest_herders(problem))
        if not plan.feasible:
            if report.all_caged and report.min_margin > cfg.step_slack:
                # No better cage in reach, but the flock is caged: herd with the margin it has
                # (the planner reshapes the cage on the way).
                self._plan_from_this_cage(now, f"acquisition infeasible ({plan.reason}); the flock is caged "
                                               f"(margin {report.min_margin:.3f} m): herding with this cage",
                                          "caged below d_CSM")
                return
            self._finish(now, False, f"cage acquisition infeasible: {plan.reason}")
            return
        chosen = [available[i] for i in plan.herders]
        targets = herders.copy()
        targets[chosen] = plan.targets
        s.team = tuple(sorted(chosen))
        self._event(now, f"acquiring with {plan.team_size} herders, cage radius {plan.cage_radius:.2f} m, "
                         f"arrival in {plan.arrival_time:.1f} s")
        self._stage = "acquiring"
        self._set(Phase.ACQUIRING, plan.arrival_time + cfg.settle_time + 1.0, "acquiring the cage", now,
                  targets, plan.arrival_time)

    def _leave_behind(self, now, herders, sheep):
        """Failed herders standing in the cage leave it after a path that closed the cage
        without them, if the others still cage the measured flock alone
        (rrt_caging_planner.fixed_herders_released); they stay obstacles."""
        if not self.standing or self._plan is None or not self._plan.releases_fixed:
            return
        members = self.members(herders)
        fixed = np.array([i in self.standing for i in members])
        if fixed.any() and fixed_herders_released(herders[members], sheep, fixed, self.config.step_slack):
            for i in sorted(self.standing):
                self.left_behind[i] = self.standing.pop(i)
                self._event(now, f"the cage no longer needs failed herder {i}: it is left behind")

    def _plan_from_this_cage(self, now, event: str, reason: str):
        """Keep the measured cage: the available herders plan from where they stand."""
        self.state.team = tuple(self.available)
        self.state.widenings = 0
        self._reforming = False
        self._event(now, event)
        self._stage = "plan"
        self._set(Phase.HOLDING, 0.0, reason, now)

    def _widen(self, now, herders, sheep, members, fixed, report: CageReport) -> bool:
        """One widening move (margin_recovery.py) of a measured cage below
        ``recovery_margin`` as a herding phase, checked like a path step, or a hold if it
        is too thin for that; True if one was started. ``report``: the members' measured
        cage, as the caller verified it."""
        s, cfg = self.state, self.config
        c0 = herders[members]
        if not report.all_caged or report.min_margin >= cfg.recovery_margin or s.widenings >= cfg.max_recovery_steps:
            return False
        # The largest eps_r with eps_r / v_r < T_max (_herding_duration), a little inside it.
        budget = 0.9 * ((report.min_margin - cfg.step_slack - cfg.sheep_speed * self._sheep_age)
                        / (2.0 + cfg.sheep_speed / cfg.herder_speed))
        # No move this short can widen the cage.
        move = (widening_move(c0, sheep, budget, self.planning_map.workspace, movable=~fixed, report=report)
                if 2.0 * budget >= MIN_GAIN else None)
        duration = None
        if move is not None:
            safety = check_move(c0, move.configuration, sheep, cfg.herder_speed, cfg.sheep_speed, report=report)
            duration = self._herding_duration(safety, cfg.step_slack) if safety.safe else None
        if duration is None:
            if report.min_margin > cfg.step_slack + PLANNING_ROOM:
                return False           # as wide as moves make it, and wide enough to plan from
            # Too thin to move or to plan from: the still herders repel the flock towards
            # the cage's middle, which widens it.
            why = (f"cage too thin to widen or plan from (margin {report.min_margin:.3f} m, sheep poses "
                   f"{self._sheep_age:.2f} s old)")
            if s.widenings == 0 or not self._widening_held:     # one event per streak of holds
                self._event(now, f"{why}: holding for the flock to settle before planning")
            self._widening_held = True
            s.widenings += 1
            self._set(Phase.REPULSION, self._hold_time, f"{why}: holding", now)
            return True
        if s.widenings == 0 or self._widening_held:     # the first move, or the first after holds
            self._event(now, f"widening the cage before planning (margin {report.min_margin:.3f} m, "
                             f"wanted {cfg.recovery_margin} m)")
        self._widening_held = False
        s.widenings += 1
        s.steps += 1
        targets = herders.copy()
        targets[members] = move.configuration
        self._set(Phase.HERDING, duration, f"widening the cage (margin {report.min_margin:.3f} m)", now, targets,
                  duration)
        return True

    def _fixed(self, members) -> np.ndarray:
        """Per member: a failed herder standing in the cage (it cannot move)."""
        return np.array([i in self.standing for i in members])

    def _check_acquired(self, now, herders, sheep):
        report = verify_cage(herders[list(self.state.team)], sheep)
        if report.all_caged:
            self._event(now, f"cage acquired (margin {report.min_margin:.3f} m)")
            self.state.widenings = 0
            self._stage = "plan"
        else:
            self._event(now, "acquisition ended without a cage: trying again")
            self._stage = "acquire"
        self._set(Phase.HOLDING, 0.0, "verifying the acquired cage", now)

    def _next_phase(self, now, herders, sheep):
        s, cfg = self.state, self.config
        if s.phase == Phase.HERDING:    # a herding phase ends: repulsion, herders still
            self._set(Phase.REPULSION, cfg.repulsion_ratio * s.herding_duration, "repulsion", now)
            return
        if self.map.contains_goal(sheep).all():
            self._finish(now, True, "every sheep is in the goal region")
            return
        team = self._members
        c0 = herders[team]
        if s.path_index >= self._plan.steps:
            self._replan(now, "the cage has closed in front of the failed herders" if self._plan.releases_fixed
                         else "the path ended before the flock reached the goal")
            return
        target = self._plan.configurations[s.path_index + 1]
        for fraction in (1.0, 0.5, 0.25):
            c1 = c0 + fraction * (target - c0)
            move = check_move(c0, c1, sheep, cfg.herder_speed, cfg.sheep_speed)
            if not move.safe and "does not cage" in move.reason:
                self._event(now, f"the measured flock is not caged ({move.reason}): re-acquiring")
                self._stage = "acquire"
                self._set(Phase.HOLDING, 0.0, "cage lost: re-acquiring", now)
                return
            duration = self._herding_duration(move, self.plan_slack)
            if move.safe and duration is not None:
                break
        else:
            s.holds += 1
            if s.holds > cfg.max_holds:
                why = move.reason or (f"slack {move.slack:.3f} m at full speed leaves no phase above the path's "
                                      f"slack {self.plan_slack} m")
                self._replan(now, f"step {s.path_index + 1} stayed unsafe for the measured sheep ({why})")
                return
            self._set(Phase.REPULSION, self._hold_time,
                      f"holding: step {s.path_index + 1} unsafe for the measured sheep", now)
            return
        s.holds = 0
        if fraction < 1.0 and self._unfollowed_partial_step(c0):
            self._replan(now, f"the herders did not follow {self.config.max_holds + 1} partial moves of step "
                              f"{s.path_index + 1} in a row (each left them within {MIN_PROGRESS * 1e3:g} mm "
                              f"of where they stood)")
            return
        self._partial_from = (s.path_index, c0.copy()) if fraction < 1.0 else None
        if fraction == 1.0:
            self._unfollowed = 0
            s.path_index += 1
            s.replans_in_a_row = 0
        targets = self._held_positions.copy() if self._held_positions is not None else herders.copy()
        targets[team] = c1
        s.steps += 1
        self._set(Phase.HERDING, duration, f"step {s.path_index}/{self._plan.steps}" + ("" if fraction == 1.0 else
                  f" ({fraction:g} of it: the full step is unsafe for the measured sheep)"), now, targets, duration)

    def _unfollowed_partial_step(self, c0) -> bool:
        """Count a partial step of the current path step that the herders, now at ``c0``,
        did not follow; True once more than ``max_holds`` in a row were not."""
        last = self._partial_from
        if last is not None and last[0] == self.state.path_index and last[1].shape == c0.shape \
                and np.max(np.hypot(*(c0 - last[1]).T)) < MIN_PROGRESS:
            self._unfollowed += 1
        else:
            self._unfollowed = 0
        if self._unfollowed > self.config.max_holds:
            self._unfollowed, self._partial_from = 0, None
            return True
        return False

    def _herding_duration(self, move, slack: float) -> float | None:
        """T of a herding phase for a safe move, or None if no T keeps ``slack`` [m].

        Proposition 2 with the slack: margin - 2 eps_r - v_s (age + T) > slack, for
        the phase as it is commanded (the herders' settling time included), not only for
        the move at full speed; ``age`` is the measured sheep poses' (they may have
        wandered since).
        """
        cfg = self.config
        shortest = move.shortest_phase
        longest = ((move.min_margin - 2.0 * move.max_displacement - slack) / cfg.sheep_speed
                   - self._sheep_age)
        if longest <= shortest:
            return None
        return min(shortest + cfg.settle_time, shortest + 0.9 * (longest - shortest))

    def _replan(self, now, why: str):
        self.state.replans += 1
        self.state.replans_in_a_row += 1
        self._event(now, f"re-planning: {why}")
        if self.state.replans_in_a_row > self.config.max_replans:
            self._finish(now, False, f"gave up after {self.config.max_replans} re-plans in a row: {why}")
            return
        self.state.holds = self.state.widenings = 0
        self._stage = "plan"
        self._set(Phase.HOLDING, 0.0, f"re-planning: {why}", now)

    def _finish(self, now, success: bool, reason: str):
        s = self.state
        s.finished, s.success = True, success
        self._stage = "finished"
        self._event(now, ("mission complete: " if success else "mission failed: ") + reason)
        self._set(Phase.DONE if success else Phase.HOLDING, 0.0, reason, now)

    def _set(self, phase, duration, reason, now, targets=None, herding_duration=0.0):
        s = self.state
        s.phase, s.phase_duration, s.reason, s.phase_start = phase, duration, reason, now
        s.targets = None if targets is None else np.asarray(targets, dtype=float)
        s.herding_duration = herding_duration if phase in (Phase.HERDING, Phase.ACQUIRING) else s.herding_duration
        s.sequence += 1

    def _event(self, now, text: str):
        self.state.events.append(f"t={now:.2f} s: {text}")


def _reindexed(report: CageReport, herders: list[int]) -> CageReport:
    """``report`` of a subset of the herders, its chains in the indices of all of them."""
    if herders == list(range(len(herders))):
        return report
    def full(cage):
        segment = cage.weakest_segment
        return cage._replace(chain=tuple(herders[i] for i in cage.chain),
                             weakest_segment=None if segment is None else tuple(herders[i] for i in segment))
    return replace(report, sheep=tuple(full(c) for c in report.sheep))
