"""
The RRT caging planner's configuration and its result (no ROS).

Metres, seconds, metres per second; the benchmark environments use their own world units.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import time

from herding_planner.caging.points import non_negative, positive
from herding_planner.caging.potential import DEFAULT_POTENTIAL, DistancePotential
import numpy as np

VARIANTS = ('paper', 'guided')
GOAL_TESTS = ('sheep', 'sheep_and_herders')
TIME_CLOCKS = ('wall', 'cpu')
# The running system's sheep predictions (planner node parameter sheep_prediction).
SHEEP_PREDICTIONS = ('carried', 'repulsion')


@dataclass(frozen=True)
class PlannerConfig:
    herder_speed: float = 0.2  # v_r [m/s]
    sheep_speed: float = 0.08  # v_s: the sheep's speed bound while herding [m/s]
    variant: str = 'guided'
    goal_test: str = 'sheep'  # "sheep_and_herders": the authors' code's test
    time_limit: float = 30.0  # [s] of planning (wall clock, or CPU: time_clock)
    # "wall", or "cpu": the planning process's own CPU time, so that a machine busy with
    # other work does not cut the search short; then wall_time_cap bounds the wait.
    time_clock: str = 'wall'
    wall_time_cap: float | None = None  # [s] of wall clock at most, whatever time_clock says
    seed: int | None = 0
    rho: float = 0.05  # probability of a random action (Proposition 3)
    directions: int = 16  # action directions: delta_phi = 2 pi / directions
    magnitudes: int = 4  # action lengths m * delta_d, m = 0..magnitudes
    # The tree's longest action as a share of Proposition 2's safe displacement bound. The
    # shortcut's edges are held to the bound itself with the step slack, as the running
    # system holds every step (docs/results/lagging_flock_and_step_room.md).
    step_fraction: float = 0.9
    min_node_distance: float | None = None  # epsilon; default 0.1 % of the formation's diameter
    translation_range: float | None = None  # random translations up to this; default the diameter
    guidance: float = 0.7  # guided: probability of a guided sample
    connect_steps: int = 12  # guided: actions per extension
    shortcut: bool = True  # guided: shortcut the path (same checks)
    sheep_relaxation: float | None = (
        None  # repulsion travel of the prediction [m]; default 10 % of the diameter
    )
    sheep_spacing: float = 0.0  # predicted sheep keep this far apart [m]
    # t_R / t_H of the mission: > 0 predicts the sheep by the paper's repulsion rule, standing
    # while the herders move and repelled for this times the step's herding time
    # (sheep_prediction.predict_repelled); 0: carried with the cage, then settled by
    # sheep_relaxation (sheep_prediction.predict_sheep), for planners without a mission.
    repulsion_ratio: float = 0.0
    sheep_repulsion_speed: float = 0.2  # v_R of eq. (6) for that prediction [m/s]
    # Cages of the path keep this margin [m], or the start's margin if that is lower
    # (a start near the fence).
    min_margin: float = 0.0
    # Every step must beat Proposition 2 by this much [m], as the running system demands
    # of a step before it executes it (phase_scheduler.MissionConfig.step_slack).
    step_slack: float = 0.0
    # A step may not leave the sheep, wherever they run in it at v_s, a margin below this
    # [m] (or below its start node's own, if that is lower): a worst-case flock cannot wear
    # a path's cages thinner. 0: Proposition 2 alone, as the paper.
    wear_floor: float = 0.0
    potential: DistancePotential = DEFAULT_POTENTIAL
    max_nodes: int = 500_000
    # An attempt ends after this many iterations per node of max_nodes, too: a tree whose
    # edges are nearly all refused would otherwise never spend a node budget, and an
    # attempt with no time limit (offline missions) would never end. Attempts take 0.2-2.
    max_iterations_per_node: float = 10.0
    # guided: a search that ends without reaching the goal returns the path to the node
    # that took the flock farthest along its guidance path, if that is at least
    # min_partial_progress [m] beyond the start (PlanResult.partial): a receding-horizon
    # mission executes it and plans on from there. Off for benchmarks of full paths.
    partial_paths: bool = False
    min_partial_progress: float = 0.1
    # A start below min_margin (a worn cage) is first widened in up to this many edges of
    # widening moves (caging/widening.py), each admitted like any edge, and the search
    # grows from the widened cage with its margin as the floor: a tree grown from the thin
    # start itself keeps its margin and creeps in millimetre steps. 0: off, as the paper.
    start_widening: int = 0

    def __post_init__(self):
        positive(self.herder_speed, 'herder_speed')
        non_negative(self.sheep_speed, 'sheep_speed')
        non_negative(self.min_margin, 'min_margin')
        non_negative(self.step_slack, 'step_slack')
        positive(self.min_partial_progress, 'min_partial_progress')
        if self.start_widening < 0:
            raise ValueError(f'start_widening must be >= 0, got {self.start_widening}')
        non_negative(self.wear_floor, 'wear_floor')
        non_negative(self.repulsion_ratio, 'repulsion_ratio')
        non_negative(self.sheep_repulsion_speed, 'sheep_repulsion_speed')
        positive(self.max_iterations_per_node, 'max_iterations_per_node')
        positive(self.time_limit, 'time_limit')
        if self.time_clock not in TIME_CLOCKS:
            raise ValueError(f'time_clock must be one of {TIME_CLOCKS}, got {self.time_clock!r}')
        if self.wall_time_cap is not None:
            positive(self.wall_time_cap, 'wall_time_cap')
        if self.variant not in VARIANTS:
            raise ValueError(f'variant must be one of {VARIANTS}, got {self.variant!r}')
        if self.goal_test not in GOAL_TESTS:
            raise ValueError(f'goal_test must be one of {GOAL_TESTS}, got {self.goal_test!r}')
        if not 0.0 < self.rho <= 1.0:
            raise ValueError(
                f'rho must be in (0, 1] to keep probabilistic completeness, got {self.rho}'
            )
        if not 0.0 < self.step_fraction <= 1.0:
            raise ValueError(f'step_fraction must be in (0, 1], got {self.step_fraction}')
        if self.directions < 3 or self.magnitudes < 1:
            raise ValueError('directions must be >= 3 and magnitudes >= 1')


@dataclass(frozen=True)
class PlanResult:
    """A caging path from the start to the goal, or why there is none."""

    success: bool
    reason: str
    configurations: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 2)))  # (L, n, 2)
    sheep: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 2)))  # (L, m, 2)
    margins: np.ndarray = field(default_factory=lambda: np.zeros(0))  # (L,) cage margin [m]
    step_displacement: np.ndarray = field(default_factory=lambda: np.zeros(0))  # (L-1,) eps_r [m]
    step_shortest_phase: np.ndarray = field(default_factory=lambda: np.zeros(0))  # eps_r / v_r [s]
    step_longest_phase: np.ndarray = field(
        default_factory=lambda: np.zeros(0)
    )  # sup of safe T [s]
    planning_time: float = 0.0
    iterations: int = 0
    tree_size: int = 0
    variant: str = ''
    unreachable: bool = (
        False  # no free path for the flock to the goal at all: trying again will not help
    )
    # The path ends where the free herders cage the flock without the fixed ones (not in
    # the goal): plan(release_fixed=True)'s goal; the fixed herders may then be left behind.
    releases_fixed: bool = False
    # A guided search that timed out: how far along its guidance path [m] (of path_length)
    # the flock got at the tree's most advanced node, to tell "stuck at the start" from
    # "stuck half-way".
    flock_progress: float = 0.0
    path_length: float = 0.0
    # The path ends at that node, not in the goal (PlannerConfig.partial_paths): a step
    # of a receding horizon, to be planned on from where it ends.
    partial: bool = False

    @property
    def steps(self) -> int:
        return max(0, len(self.configurations) - 1)

    @classmethod
    def failure(
        cls, reason: str, started: float, variant: str, iterations: int = 0, size: int = 0
    ) -> PlanResult:
        """Return a failed attempt begun at ``started`` (time.perf_counter) and why."""
        return cls(
            False,
            reason,
            planning_time=time.perf_counter() - started,
            iterations=iterations,
            tree_size=size,
            variant=variant,
        )
