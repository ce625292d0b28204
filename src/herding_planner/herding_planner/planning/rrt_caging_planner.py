"""
The RRT caging planner (paper section 9, Algorithms 4-6) and a guided variant.

A tree node holds a herder configuration c (n, 2) and the predicted sheep positions f
(m, 2). An edge c_near -> c_new is added only if (AddVertex, Algorithm 6)

1. the straight-line team motion is collision-free (otherwise the last configuration
   before the collision is taken instead),
2. c_new cages the predicted sheep f' (CageVerification, Algorithm 3),
3. c_near and c_new are safely connected for the sheep f at c_near (AreSafelyConnected,
   Proposition 2 at full herder speed: margin > eps_s + 2 eps_r + step_slack,
   eps_s = (v_s/v_r) eps_r; the slack is 0 unless the running system asks for one), and
   with a ``wear_floor`` > 0 the sheep, wherever they run from f in the step, keep at
   c_new a margin of at least the floor or c_near's own if lower,
4. c_new is more than epsilon from every node of the tree.

Both variants share that function, so every edge of every returned path passes the
same checks. They differ only in where they sample and how far they extend:

* ``variant="paper"``: Algorithm 4 as published. A random tree node, then with
  probability 0.5 a random translation of it (shape kept) or a random perturbation
  (every herder moved in a random direction by less than margin/2, so the result
  still cages); extend from the nearest node by one discretised action (Algorithm 5):
  the best action with probability 1 - rho, a random one with probability rho.
* ``variant="guided"`` (ours): additionally, with probability ``guidance``, sample a
  cage ahead of the most advanced node along a clearance-weighted shortest path for
  the flock (guidance.py) -- the widest regular polygon about the flock that fits the
  local clearance, or the node's own shape carried along -- or reshape the cage where
  the flock is; extend up to ``connect_steps`` actions towards the sample (RRT-Connect
  style), herders blocked by a wall sliding along it; explore more widely while the
  flock makes no headway; shortcut the found path with the same checks.

Fixed herders (a failed robot standing in the cage) keep their places. With
``release_fixed`` the search first only closes the cage without them
(:func:`fixed_herders_released`), so that they can be left behind.

With ``partial_paths`` (the running system's receding horizon) a guided search that ends
without reaching the goal returns the path to the node that took the flock farthest along
its guidance path, if that is far enough to count; the mission executes it and plans on.

Sheep prediction: sheep_prediction.py (with the mission's t_R/t_H, the paper's repulsion
rule: the sheep stand while the herders move, then are repelled; without, they move with
the cage and settle away from the nearest herder). It is only used to *plan*: safety
never rests on it, as each step is checked against the sheep's worst case (Proposition 2)
and the running system re-verifies with measured positions.

Units: metres, seconds, metres per second; the benchmark environments use their own
world units with v_s = v_r (the authors' 3 * eps_r rule).
"""

from __future__ import annotations

from dataclasses import replace
import math
import time

from herding_planner.caging.cage_verification import cage_margin, verify_cage
from herding_planner.caging.points import as_points
from herding_planner.caging.potential import DEFAULT_POTENTIAL, DistancePotential
from herding_planner.caging.safe_moves import is_safe_step
from herding_planner.caging.widening import widening_move
from herding_planner.planning import compiled_extension, compiled_shortcut
from herding_planner.planning import rrt_samplers as samplers
from herding_planner.planning.compiled_search import grow, ITERATIONS
from herding_planner.planning.guidance import clearance_grid, ClearanceGrid, guidance_path
from herding_planner.planning.maps import HerdingMap
from herding_planner.planning.planner_config import (
    GOAL_TESTS,
    PlannerConfig,
    PlanResult,
    TIME_CLOCKS,
    VARIANTS,
)
from herding_planner.planning.rrt_tree import Deadline, SearchTree
from herding_planner.planning.sheep_prediction import predict_repelled, predict_sheep
from herding_planner.planning.team_motion import closest_approach, motion_is_free
from herding_planner.planning.workspace import line_edges
import numpy as np
from numpy.typing import ArrayLike

# The configuration and the result are this module's API too.
# A measured sheep may overlap a wall by this much [m]: a sheep robot touching one, seen
# through the mocap's calibration and the simulators' polygonal walls, is still a start.
SHEEP_WALL_TOLERANCE = 0.005
# An edge of the start's widening chain must raise the predicted flock's margin by this
# much [m]: steps from a thin cage are a few millimetres, and gain a fraction of that.
_WIDENING_GAIN = 1e-4

__all__ = [
    'GOAL_TESTS',
    'TIME_CLOCKS',
    'VARIANTS',
    'CagingPlanner',
    'PlanResult',
    'PlannerConfig',
    'fixed_herders_released',
]


class CagingPlanner:
    """Plans caging paths on one map; reusable for many start/goal pairs."""

    def __init__(self, herding_map: HerdingMap, config: PlannerConfig | None = None):
        config = config or PlannerConfig()
        self.map = herding_map
        self.workspace = herding_map.workspace
        self.config = config
        self._grid: ClearanceGrid | None = None

    @property
    def grid(self) -> ClearanceGrid:
        if self._grid is None:
            self._grid = clearance_grid(self.workspace)
        return self._grid

    # ------------------------------------------------------------------ the shared checks

    def _in_goal(self, config: np.ndarray, sheep: np.ndarray) -> bool:
        if self.releasing:
            return fixed_herders_released(
                config, sheep, self.fixed_herders, self._floor, self.config.potential
            )
        if not self.map.contains_goal(sheep).all():
            return False
        return self.config.goal_test == 'sheep' or bool(self.map.contains_goal(config).all())

    def _safe_and_caging(self, c0, f0, margin0: float, c1, settle: bool = True):
        """
        (sheep, margin) at c1 if c0 -> c1 is a safe move that ends in a cage, else None.

        AreSafelyConnected (Proposition 2 at full herder speed, for the sheep f0 at c0),
        then CageVerification of c1 with the predicted sheep (``settle`` False: sheep that
        move with the cage but do not settle in its middle).
        """
        eps_r = float(np.linalg.norm(c1 - c0, axis=1).max())
        if eps_r <= 0.0:
            return None
        eps_s = self.config.sheep_speed / self.config.herder_speed * eps_r
        if not is_safe_step(margin0 - self.config.step_slack, eps_r, eps_s):
            return None
        if not compiled_extension.keeps_margin(c1, f0, margin0, eps_r, self._kernel_params()):
            return None
        f1 = self._predict(f0, c0, c1) if settle else predict_sheep(f0, c0, c1, 0.0)
        caged, margin = cage_margin(c1, f1)
        if not caged or margin < self._floor:
            return None
        return f1, margin

    @property
    def _repulsion_time(self) -> float:
        """Seconds of repulsion per metre of a step's largest herder move; 0: carried sheep."""
        return self.config.repulsion_ratio / self.config.herder_speed

    def _predict(self, f0, c0, c1):
        """Return the sheep predicted after c0 -> c1, as the kernel predicts them at an edge."""
        cfg = self.config
        if self._repulsion_time > 0:
            return predict_repelled(
                f0, c0, c1, self._repulsion_time, cfg.sheep_repulsion_speed, cfg.sheep_spacing
            )
        return predict_sheep(f0, c0, c1, self._relaxation, cfg.sheep_spacing)

    # ------------------------------------------------------------------ actions

    def _max_step(self, margin: float) -> float:
        """Return the largest herder displacement a step from a node of this margin may use."""
        cfg = self.config
        return float(
            compiled_extension.max_step(
                margin, cfg.step_fraction, cfg.step_slack, cfg.sheep_speed / cfg.herder_speed
            )
        )

    def _kernel_params(self) -> np.ndarray:
        """
        Return the search's settings as compiled_extension.extend() takes them.

        Once plan() has set the floor, epsilon and the sheep's relaxation.
        """
        cfg, grid, x = self.config, self.grid, compiled_extension
        params = np.zeros(x.PARAMS)
        params[x.RHO], params[x.DIRECTIONS], params[x.MAGNITUDES] = (
            cfg.rho,
            cfg.directions,
            cfg.magnitudes,
        )
        params[x.STEP_FRACTION], params[x.STEP_SLACK] = cfg.step_fraction, cfg.step_slack
        params[x.SPEED_RATIO] = cfg.sheep_speed / cfg.herder_speed
        params[x.FLOOR], params[x.EPSILON], params[x.RELAXATION] = (
            self._floor,
            self._epsilon,
            self._relaxation,
        )
        params[x.SPACING], params[x.RADIUS] = cfg.sheep_spacing, self.workspace.robot_radius
        params[x.ORIGIN_X], params[x.ORIGIN_Y], params[x.RESOLUTION] = (
            grid.origin[0],
            grid.origin[1],
            grid.resolution,
        )
        params[x.SLIDE] = 1.0 if cfg.variant == 'guided' else 0.0
        params[x.WEAR_FLOOR] = cfg.wear_floor
        params[x.REPULSION_TIME] = self._repulsion_time
        params[x.REPULSION_SPEED] = cfg.sheep_repulsion_speed
        return params

    # ------------------------------------------------------------------ planning

    def plan(
        self,
        herders: ArrayLike,
        sheep: ArrayLike,
        fixed: ArrayLike | None = None,
        time_limit: float | None = None,
        seed: int | None = None,
        release_fixed: bool = False,
    ) -> PlanResult:
        """
        Return a caging path from ``herders`` (n, 2) around ``sheep`` (m, 2) to the goal.

        ``fixed``: (n,) booleans, herders that cannot move (a failed herder standing in
        the cage); they keep their positions on the whole path and still count for
        the cage and for collisions. ``release_fixed`` (guided): plan only until the
        others cage the flock without the fixed herders, with at least the margin floor
        (:func:`fixed_herders_released`; no steps if they already do); the result says
        ``releases_fixed``. The guided sampler then draws rings about the flock inside
        the fixed herders.
        """
        cfg = self.config
        started = time.perf_counter()
        limit = cfg.time_limit if time_limit is None else time_limit
        out_of_time = Deadline(limit, cfg.time_clock, cfg.wall_time_cap)
        # Writeable copies in C order, as the compiled kernels were compiled for (another
        # array type, a read-only one too, would compile them anew, for seconds).
        herders = np.array(as_points(herders, 'herders'), dtype=float, order='C')
        sheep = np.array(as_points(sheep, 'sheep'), dtype=float, order='C')
        self.fixed_herders = (
            np.zeros(len(herders), dtype=bool)
            if fixed is None
            else np.ascontiguousarray(fixed, dtype=bool)
        )
        if self.fixed_herders.shape != (len(herders),):
            raise ValueError(
                f'fixed must hold one flag per herder ({len(herders)}), '
                f'got shape {self.fixed_herders.shape}'
            )
        if np.count_nonzero(~self.fixed_herders) == 0:
            return self._failure('every herder is fixed: nothing can move', time.perf_counter())
        rng = np.random.default_rng(cfg.seed if seed is None else seed)
        report = verify_cage(herders, sheep, cfg.potential)
        if not report.all_caged:
            bad = next(s for s in report.sheep if not s.caged) if report.sheep else None
            return self._failure(f'no initial cage: {bad.reason if bad else "no sheep"}', started)
        if not self.workspace.points_free(herders).all():
            blocked = np.flatnonzero(~self.workspace.points_free(herders)).tolist()
            return self._failure(
                f'no initial cage: herders {blocked} start in collision with the map', started
            )
        sheep_free = self.workspace.points_free(
            sheep, max(0.0, self.workspace.robot_radius - SHEEP_WALL_TOLERANCE)
        )
        if not sheep_free.all():
            return self._failure(
                f'sheep {np.flatnonzero(~sheep_free).tolist()} start inside an obstacle or '
                f'outside the map',
                started,
            )
        if closest_approach(herders, herders) < 2.0 * self.workspace.robot_radius:
            return self._failure(
                'no initial cage: two herders start closer than two robot radii', started
            )

        if report.min_margin <= cfg.step_slack:
            return self._failure(
                f"the start's cage margin {report.min_margin:.3f} m leaves no step above the "
                f'step slack {cfg.step_slack} m',
                started,
            )
        # The floor is min_margin, or the start's margin if that is lower: a start near the
        # fence may use any margin above its own (a floor that rose with every node's own
        # margin would lock a cage that gained some in a passage out of trading it back).
        self._floor = min(cfg.min_margin, report.min_margin)
        # (A start the others already cage alone gives a path of no steps that releases.)
        self.releasing = bool(
            release_fixed and self.fixed_herders.any() and cfg.variant == 'guided'
        )
        self.diameter = float(np.max(np.linalg.norm(herders[:, None] - herders[None], axis=-1)))
        # Small: a node of small margin may only take steps of a fraction of its margin.
        self._epsilon = (
            cfg.min_node_distance if cfg.min_node_distance is not None else 1e-3 * self.diameter
        )
        # Every child of the start lies within sqrt(n) first steps of it (configuration
        # distance): if that is within epsilon, the tree can never grow; say so at once
        # rather than spend the whole time limit at one node.
        first_step = self._max_step(report.min_margin)
        if math.sqrt(len(herders)) * first_step <= self._epsilon:
            return self._failure(
                f"the start's cage margin {report.min_margin:.3f} m allows herder steps of "
                f'{1e3 * first_step:.2f} mm at most, too short to leave the start (nodes '
                f'{1e3 * self._epsilon:.2f} mm apart)',
                started,
            )
        self.translation = (
            cfg.translation_range if cfg.translation_range is not None else self.diameter
        )
        self._relaxation = (
            cfg.sheep_relaxation if cfg.sheep_relaxation is not None else 0.1 * self.diameter
        )

        path = None
        if cfg.variant == 'guided':
            path = guidance_path(
                self.grid,
                sheep.mean(axis=0),
                self.map.goal,
                min_clearance=0.0,
                preferred_clearance=0.5 * self.diameter,
            )
            if path is None:
                return replace(
                    self._failure(
                        'goal unreachable: no free path for the flock to the goal region', started
                    ),
                    unreachable=True,
                )

        # Buckets of node centroids a few epsilon wide, at least 1/400 of the map across.
        extent = self.workspace.extent
        cell = max(self._epsilon, max(extent[2] - extent[0], extent[3] - extent[1]) / 400.0)
        tree = SearchTree(len(herders), len(sheep), extent, cell)
        if self.releasing:  # "progress": how near the free herders are to caging alone
            progress_kind = compiled_extension.RELEASE_PROGRESS
            start_progress = compiled_extension.release_score(herders, sheep, self.fixed_herders)
        elif path is not None:
            progress_kind = compiled_extension.PATH_PROGRESS
            start_progress = compiled_extension.path_progress(sheep, path.points, path.arclength)
        else:
            progress_kind = compiled_extension.NO_PROGRESS
            start_progress = 0.0
        tree.add(herders, sheep, -1, report.min_margin, start_progress)
        if self._in_goal(herders, sheep):
            return self._result(tree, 0, started, 0)
        if cfg.start_widening > 0 and not self.releasing and report.min_margin < cfg.min_margin:
            self._widen_start(tree, path)

        connect = cfg.connect_steps if cfg.variant == 'guided' else 1
        search = _Search(self, tree, path, progress_kind, connect)
        max_iterations = cfg.max_iterations_per_node * cfg.max_nodes
        while (
            not out_of_time()
            and tree.size < cfg.max_nodes
            and search.iterations < max_iterations
        ):
            goal = search.batch(rng)
            if goal >= 0 and self._in_goal(tree.configs[goal], tree.sheep[goal]):
                return self._result(tree, goal, started, search.iterations)
        iterations = search.iterations
        if tree.size >= cfg.max_nodes:
            reason = (
                f'node budget spent: {tree.size} nodes in {out_of_time.spent()} '
                f'({iterations} iterations)'
            )
        elif iterations >= max_iterations:
            reason = (
                f'iteration bound reached: {iterations} iterations '
                f'({cfg.max_iterations_per_node:g} per node of the budget) grew only '
                f'{tree.size} nodes in {out_of_time.spent()}'
            )
        else:
            reason = (
                f'time out after {out_of_time.spent()} '
                f'({iterations} iterations, {tree.size} nodes)'
            )
        if path is None or self.releasing:
            return self._failure(reason, started, iterations, tree.size)
        best = float(tree.progress[: tree.size].max())
        reason = f'{reason}; the flock got {best:.2f} of {path.length:.2f} m along its path'
        partial = (
            self._partial_result(tree, path, started, iterations, reason)
            if cfg.partial_paths
            else None
        )
        if partial is not None:
            return partial
        return replace(
            self._failure(reason, started, iterations, tree.size),
            flock_progress=best,
            path_length=path.length,
        )

    def _widen_start(self, tree: SearchTree, path) -> None:
        """
        Grow a chain of widening edges from a start below min_margin.

        The start is the tree's only node; each edge is a widening move in place
        (caging/widening.py) within the node's step bound and admitted like any edge, until
        the margin reaches min_margin or stops rising; then raise the floor to the chain's
        last margin, so that the search grows from the widened cage rather than creep from
        the thin one.
        """
        cfg, node = self.config, 0
        for _ in range(cfg.start_widening):
            c, f, margin = tree.configs[node], tree.sheep[node], float(tree.margin[node])
            if margin >= cfg.min_margin:
                break
            move = widening_move(
                c,
                f,
                self._max_step(margin),
                self.workspace,
                movable=~self.fixed_herders,
                min_gain=_WIDENING_GAIN,
                potential=cfg.potential,
                in_place=True,
            )
            # The sheep are held where they are: the chain is made for the measured flock,
            # which need not settle as the prediction has it (a jammed flock does not).
            edge = (
                None
                if move is None
                else self._edge(c, f, margin, move.configuration, settle=False)
            )
            if move is None or edge is None or edge[1] < margin + _WIDENING_GAIN:
                break
            progress = (
                compiled_extension.path_progress(edge[0], path.points, path.arclength)
                if path is not None
                else 0.0
            )
            node = tree.add(move.configuration, edge[0], node, edge[1], progress)
        self._floor = min(cfg.min_margin, float(tree.margin[node]))

    # ------------------------------------------------------------------ results

    def _failure(
        self, reason: str, started: float, iterations: int = 0, size: int = 0
    ) -> PlanResult:
        return PlanResult.failure(reason, started, self.config.variant, iterations, size)

    def _partial_result(
        self, tree: SearchTree, path, started: float, iterations: int, why: str
    ) -> PlanResult | None:
        """
        Return the path to the tree's most advanced node as a partial plan, or None.

        None if the flock gets less than ``min_partial_progress`` beyond the start there.
        Every node keeps the
        margin floor (min_margin, or the start's margin if lower), so the path ends in a
        cage of at least that margin for the predicted sheep.
        """
        progress = tree.progress[: tree.size]
        farthest = int(np.argmax(progress))
        wanted = float(progress[0]) + self.config.min_partial_progress
        if progress[farthest] < wanted:
            return None

        def far_enough(config, sheep) -> bool:
            return compiled_extension.path_progress(sheep, path.points, path.arclength) >= wanted

        result = self._result(tree, farthest, started, iterations, accept=far_enough)
        reached = compiled_extension.path_progress(result.sheep[-1], path.points, path.arclength)
        return replace(
            result,
            partial=True,
            flock_progress=reached,
            path_length=path.length,
            reason=f'a partial path of {result.steps} steps: {why}; it takes the flock from '
            f'{progress[0]:.2f} to {reached:.2f} m',
        )

    def _result(
        self, tree: SearchTree, goal: int, started: float, iterations: int, accept=None
    ) -> PlanResult:
        """
        Return the path to node ``goal``, shortcut (guided) where that keeps its end.

        A shorter path must still end where ``accept(configuration, sheep)`` holds (default:
        in the goal).
        """
        chain = tree.branch(goal)
        configs = tree.configs[chain].copy()
        sheep = tree.sheep[chain].copy()
        margins = tree.margin[chain].copy()
        if self.config.variant == 'guided' and self.config.shortcut and len(chain) > 2:
            configs, sheep, margins = self._shortcut(
                configs, sheep, margins, accept or self._in_goal
            )
        eps_r = (
            np.linalg.norm(np.diff(configs, axis=0), axis=2).max(axis=1)
            if len(configs) > 1
            else np.zeros(0)
        )
        longest = np.where(
            margins[:-1] - 2 * eps_r > 0,
            (margins[:-1] - 2 * eps_r) / self.config.sheep_speed
            if self.config.sheep_speed > 0
            else np.inf,
            0.0,
        )
        return PlanResult(
            True,
            '',
            configs,
            sheep,
            margins,
            eps_r,
            eps_r / self.config.herder_speed,
            longest,
            time.perf_counter() - started,
            iterations,
            tree.size,
            self.config.variant,
            releases_fixed=self.releasing,
        )

    def _shortcut(self, configs, sheep, margins, accept):
        """
        Greedy shortcuts, every edge of the result re-checked like a tree edge.

        From each kept node, jump to the farthest of a few later nodes whose direct
        edge passes the checks, with the sheep predicted along the new path
        (compiled_shortcut.py). If even the next node fails under the new predictions, or
        they leave the flock where ``accept(configuration, sheep)`` fails at the end, the
        original path is kept.
        """
        count, kept_configs, kept_sheep, kept_margins = compiled_shortcut.shortcut(
            np.ascontiguousarray(configs),
            np.ascontiguousarray(sheep),
            np.ascontiguousarray(margins, dtype=float),
            self.workspace.walls,
            self.grid.safe_clearance,
            self._kernel_params(),
        )
        if count == 0 or not accept(kept_configs[-1], kept_sheep[-1]):
            # The new predictions leave the flock short of the goal: keep the found path.
            return configs, sheep, margins
        return kept_configs, kept_sheep, kept_margins

    def _edge(self, c0, f0, margin0, c1, settle: bool = True):
        """(sheep, margin) at c1 if the edge c0 -> c1 passes AddVertex's checks, else None."""
        if not motion_is_free(self.workspace, c0, c1, self.grid):
            return None
        return self._safe_and_caging(c0, f0, margin0, c1, settle)


def fixed_herders_released(
    herders: ArrayLike,
    sheep: ArrayLike,
    fixed: ArrayLike,
    min_margin: float = 0.0,
    potential: DistancePotential = DEFAULT_POTENTIAL,
) -> bool:
    """
    Return whether the herders not ``fixed`` cage every sheep by themselves.

    With margin >= ``min_margin``, and every sheep nearer to one of them than to any fixed
    one.

    Then the fixed herders can be left out of the cage: its fence is the free herders'
    chain, and a sheep, whose repulsion keeps it from nearing its nearest herder, is
    not pushed onto that fence by a fixed herder nearer than the fence.
    """
    herders, sheep = np.asarray(herders, dtype=float), np.asarray(sheep, dtype=float)
    fixed = np.asarray(fixed, dtype=bool)
    if not fixed.any():
        return True
    if np.count_nonzero(~fixed) < 3:
        return False
    report = verify_cage(herders[~fixed], sheep, potential)
    if not report.all_caged or report.min_margin < min_margin:
        return False
    to_fixed = np.linalg.norm(sheep[:, None] - herders[fixed][None], axis=-1).min(axis=1)
    return bool(np.all(to_fixed > np.array([c.distance for c in report.sheep])))


class _Search:
    """One planning attempt's compiled search: its settings and state between batches."""

    BATCH = 32  # iterations per compiled call; the time limit is checked between calls

    def __init__(
        self, planner: CagingPlanner, tree: SearchTree, path, progress_kind: int, connect: int
    ):
        cfg, grid = planner.config, planner.grid
        self.planner, self.tree, self.connect = planner, tree, connect
        self.guided = path is not None
        self.progress_kind = progress_kind
        self.path_points = np.ascontiguousarray(
            path.points if path is not None else np.zeros((1, 2)), dtype=float
        )
        self.path_arclength = np.ascontiguousarray(
            path.arclength if path is not None else np.zeros(1), dtype=float
        )
        if planner.releasing:
            self.goal_kind = compiled_extension.GOAL_RELEASE
        else:
            self.goal_kind = (
                compiled_extension.GOAL_SHEEP
                if cfg.goal_test == 'sheep'
                else compiled_extension.GOAL_ALL
            )
        self.goal_edges = line_edges(planner.map.goal.boundary)
        self.params = planner._kernel_params()
        sampling = np.zeros(samplers.SETTINGS)
        sampling[samplers.DIAMETER], sampling[samplers.TRANSLATION] = (
            planner.diameter,
            planner.translation,
        )
        sampling[samplers.GUIDANCE], sampling[samplers.RELEASING] = (
            cfg.guidance,
            float(planner.releasing),
        )
        sampling[samplers.ROBOT_RADIUS] = planner.workspace.robot_radius
        sampling[samplers.ORIGIN_X], sampling[samplers.ORIGIN_Y] = grid.origin
        sampling[samplers.RESOLUTION] = grid.resolution
        sampling[samplers.MARGIN_FLOOR] = planner._floor
        self.sampling = sampling
        self.state = np.zeros(3)  # compiled_search: iterations, best progress, improved at
        self.draws = samplers.draws_per_sample(tree.n)

    @property
    def iterations(self) -> int:
        return int(self.state[ITERATIONS])

    def batch(self, rng: np.random.Generator) -> int:
        """Run one batch of iterations; returns a node that may be in the goal, or -1."""
        p, tree, cfg, grid = self.planner, self.tree, self.planner.config, self.planner.grid
        batch, connect, n = self.BATCH, self.connect, tree.n
        tree.reserve(batch * connect)
        tree.size, goal = grow(
            tree.configs,
            tree.sheep,
            tree.parent,
            tree.margin,
            tree.progress,
            tree.bucket_heads,
            tree.following,
            tree.bucket_shape,
            tree.size,
            cfg.max_nodes,
            self.state,
            rng.random((batch, self.draws)),
            rng.standard_normal(batch),
            rng.random((batch, connect)),
            rng.integers(0, cfg.directions, (batch, connect, n)),
            rng.integers(0, cfg.magnitudes + 1, (batch, connect, n)),
            self.guided,
            p.fixed_herders,
            p.workspace.walls,
            grid.safe_clearance,
            grid.away,
            grid.wall_near,
            grid.clearance,
            self.path_points,
            self.path_arclength,
            self.progress_kind,
            self.goal_edges,
            self.goal_kind,
            self.params,
            self.sampling,
        )
        return int(goal)
