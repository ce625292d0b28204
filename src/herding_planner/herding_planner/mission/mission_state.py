"""
What the phase scheduler works with.

Its configuration, the mission's state as the node publishes it, the scheduler's stages and the
events it reports (no ROS). Metres, seconds, metres per second.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import enum

from herding_common.phase import Phase
from herding_planner.caging.points import non_negative, positive
import numpy as np

ACQUISITION_MODES = ('smallest_cage', 'fewest_herders')
# A start must beat the planner's slack by this much [m] for the planner's first steps to be
# longer than its node spacing (a thousandth of a 1.5 m formation) and the search to start.
PLANNING_ROOM = 0.002
# A partial step after which no herder has moved this far [m] (well above mocap noise)
# was not followed. Partial and widening moves no longer than this are not sent: the
# herders' controllers (position_tolerance) would stand still while the sheep roam a
# herding phase; a hold (herders still, the sheep repelled) replaces them.
MIN_PROGRESS = 0.001


@dataclass(frozen=True)
class MissionConfig:
    herder_speed: float = 0.2  # v_r [m/s]
    sheep_speed: float = 0.08  # v_s [m/s]
    repulsion_ratio: float = 1.0  # t_R / t_H
    safety_margin: float = 0.15  # d_CSM of the acquisition [m]
    acquisition: str = 'smallest_cage'
    settle_time: float = 0.3  # herding time beyond eps_r / v_r, for the controllers to arrive [s]
    arrival_tolerance: float = 0.03  # acquisition ends when every herder is this close [m]
    # A herding phase ends once every herder is this close to its waypoint [m] (the bridges'
    # controllers stop at 1 mm): the rest of settle_time would only let the sheep run.
    step_arrival_tolerance: float = 0.002
    max_holds: int = 2  # holds in a row before re-planning
    # Re-plans and failed planning attempts in a row, with no full path step in between,
    # before the mission gives up (a mission that keeps advancing may re-plan more often).
    max_replans: int = 20
    max_acquisitions: int = 5
    # A path step that is not safe in full for the measured flock (it drifted from the
    # plan's prediction) is planned anew from the measured state, a receding horizon, up to
    # this many times in a row; then part of the step is taken. 0 (the default): part of it
    # at once. Offline (planning takes no simulated time) a horizon of 3 shortens missions;
    # in the closed loop each attempt to the goal took seconds while the team held, and the
    # demo became slower (docs/results/closed_loop_speed.md).
    horizon_replans: int = 0
    # A step must beat Proposition 2 by this much [m]: poses are some tens of ms old when
    # the step is checked, and commands take as long to act; in that time a sheep in
    # repulsion (up to v_R = 0.2 m/s) covers about this far.
    step_slack: float = 0.02
    standing_tolerance: float = (
        0.05  # a failed herder farther than this from where it failed has moved [m]
    )
    # A cage measured below this margin is widened in place before planning [m]; 0 = never.
    # Well below the planner's min_cage_margin: a start below that is the planner's floor
    # for the whole path, and a cage widened to it could not squeeze through a passage.
    recovery_margin: float = 0.06
    max_recovery_steps: int = 40  # widening moves before one planning attempt, at most
    # Path steps (and the planner's) beat Proposition 2 by step_slack + widening_reserve [m];
    # widening moves by step_slack alone. A path step may wear the measured cage down to its
    # slack; one worn down to step_slack could not be widened at all (no move is allowed).
    widening_reserve: float = 0.01
    # A path step or widening move may not leave the measured sheep, wherever they run in
    # its phase at v_s, a margin below this [m], or below the measured one if that is
    # lower: an escaping flock cannot wear the cage down to the slack, where no move is
    # allowed. 0: Proposition 2 alone.
    wear_floor: float = 0.0

    def kept_margin(self, margin: float) -> float:
        """Return the margin [m] a move from a cage of ``margin`` must leave (0: none)."""
        return min(margin, self.wear_floor) if self.wear_floor > 0 else 0.0

    @property
    def hold_time(self) -> float:
        """Get the length of a hold: a repulsion phase for the flock to settle [s]."""
        return self.repulsion_ratio * max(self.settle_time, 0.5)

    @property
    def path_slack(self) -> float:
        """Get what a path step must beat Proposition 2 by [m]."""
        return self.step_slack + self.widening_reserve

    def __post_init__(self):
        positive(self.herder_speed, 'herder_speed')
        positive(self.sheep_speed, 'sheep_speed')
        positive(self.repulsion_ratio, 'repulsion_ratio (t_R/t_H)')
        positive(self.safety_margin, 'safety_margin')
        non_negative(self.settle_time, 'settle_time')
        non_negative(self.step_slack, 'step_slack')
        non_negative(self.recovery_margin, 'recovery_margin')
        non_negative(self.widening_reserve, 'widening_reserve')
        non_negative(self.wear_floor, 'wear_floor')
        positive(self.arrival_tolerance, 'arrival_tolerance')
        positive(self.step_arrival_tolerance, 'step_arrival_tolerance')
        if self.acquisition not in ACQUISITION_MODES:
            raise ValueError(
                f'acquisition must be one of {ACQUISITION_MODES}, got {self.acquisition!r}'
            )
        if (
            self.max_holds < 1
            or self.max_replans < 0
            or self.max_acquisitions < 1
            or self.max_recovery_steps < 0
            or self.horizon_replans < 0
        ):
            raise ValueError(
                'max_holds and max_acquisitions must be >= 1, max_replans, max_recovery_steps and '
                'horizon_replans >= 0'
            )


@dataclass
class MissionState:
    phase: Phase = Phase.IDLE
    sequence: int = 0
    reason: str = 'waiting for a mission'
    phase_start: float = 0.0
    phase_duration: float = 0.0  # 0: until further notice [s]
    targets: np.ndarray | None = None  # (n, 2) waypoints of every herder, in moving phases
    herding_duration: float = 0.0
    path_index: int = 0
    path_length: int = 0
    replans: int = 0  # in the whole mission
    replans_in_a_row: int = 0  # since the last full path step
    horizon_replans: int = 0  # from the measured state, for a step unsafe in full (not in replans)
    horizon_in_a_row: int = 0  # since the last full path step
    plans_requested: int = 0  # planning attempts asked for (each its own planner seed)
    acquisitions: int = 0
    holds: int = 0
    widenings: int = 0  # widening moves and holds before this planning attempt
    widening_moves: int = 0  # of those, the moves
    steps: int = 0  # herding phases executed (path steps and widening moves)
    # Path steps found unsafe in full for the measured flock (Proposition 2 with the step
    # slack): each was then held, taken in part or re-planned from.
    unsafe_steps: int = 0
    finished: bool = False
    success: bool = False
    team: tuple[int, ...] = ()
    events: list[MissionEvent] = field(default_factory=list)

    def clear_widenings(self) -> None:
        """Start a new streak of widening moves and holds (for the next planning attempt)."""
        self.widenings = self.widening_moves = 0


class Stage(enum.Enum):
    """Where the scheduler is in a mission; each has one handler in MissionScheduler."""

    IDLE = 'idle'  # no mission
    ACQUIRE = 'acquire'  # choose a cage (keep the measured one, or Algorithm 1/2)
    ACQUIRING = 'acquiring'  # the team drives to the acquisition's targets
    PLAN = 'plan'  # widen a worn cage, then ask for a caging path
    PLANNING = 'planning'  # waiting for the planner's answer
    STEP = 'step'  # the path's steps, each a HERDING and a REPULSION phase
    FINISHED = 'finished'


class EventKind(enum.Enum):
    PLAN_READY = 'plan ready'
    PLANNING_FAILED = 'planning failed'
    REPLAN = 're-plan'
    HORIZON_REPLAN = 're-plan from the measured state'
    PARTIAL_STEPS_NOT_FOLLOWED = 'partial steps not followed'
    ALREADY_CAGED = 'already caged'
    CAGED_BELOW_D_CSM = 'caged below d_CSM'
    REFORMING = 're-forming from the cage that holds'
    ACQUIRING = 'acquiring'
    CAGE_ACQUIRED = 'cage acquired'
    ACQUISITION_FAILED = 'acquisition ended without a cage'
    CAGE_LOST = 'cage lost'
    WIDENING = 'widening'
    CAGE_WIDENED = 'cage widened'
    NOT_WIDENED = 'no widening move'
    SETTLING = 'holding for the flock to settle'
    SLACK_ONLY = 'planning with step_slack alone'
    HERDER_FAILED = 'herder failed'
    HERDER_RECOVERED = 'herder back'
    STANDING_HERDER_MOVED = 'failed herder moved'
    LEFT_BEHIND = 'failed herder left behind'
    HOLDING_FOR_POSES = 'holding for poses'
    FINISHED = 'mission finished'


@dataclass(frozen=True)
class MissionEvent:
    """Something the scheduler did or found, for the log (``str``) and for tests (``kind``)."""

    time: float  # [s] on the node's clock
    kind: EventKind
    text: str
    herder: int | None = None  # the herder it is about, if one

    def __str__(self) -> str:
        return f't={self.time:.2f} s: {self.text}'
