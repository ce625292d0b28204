"""
Baseline (b) of the paper's Tables 2-3: the rule the authors' published code plans by.

Not our planner and not Algorithm 4 as published (that is ``variant="paper"``): our own
implementation, for comparison only, of what the authors' code (QtHerding, its
``RRTInterpolation`` planner, github.com/dantrag/herding-by-caging) checks, as read from
its source. It never models the sheep.

* Cage: the herders' alpha complex (gudhi's squared-radius filtration) holds a
  one-dimensional hole of persistence (death - birth) at least ``threshold``, 0.25 in
  squared world units; the cage's *epsilon* is half the largest such persistence
  (0: no cage). Compiled (caging/compiled_persistence.py); ``cage_epsilon_reference``
  asks gudhi for the whole persistence diagram.
* State: every herder in free space, no two robots overlapping, and a cage.
* Move c0 -> c1: the straight team motion up to its last collision-free configuration,
  which must be a cage too; every herder's displacement with the formation's common
  translation (its centroid's) removed stays below half the larger of the two ends'
  epsilons. A pure translation always passes, however long.
* Search: a tree node picked with weight epsilon * (1 + floor(size^2 / 10^4)); with
  probability 0.5 ``near_samples`` samples near it (each herder moved uniformly in a
  disc of fraction_near * epsilon, formations wider than the start's mostly
  rejected), else one far sample (the formation translated by a uniform fraction of
  its room to the map's bounds); each sample a cage in free space, else drawn again;
  extend from the nearest tree node (the sum of per-herder distances) to the sample.
* Goal: every herder inside the goal region.

The sheep are carried along a found path by our planner's prediction
(sheep_prediction.py), so that :func:`proposition_2_breaks` can count the steps that
would let them escape. World units of the benchmark environments (v_s = v_r there).
"""

from __future__ import annotations

from dataclasses import dataclass
import time

import gudhi
from herding_planner.caging.cage_verification import verify_cage_reference
from herding_planner.caging.compiled_persistence import DONE, largest_hole_persistence
from herding_planner.caging.points import as_points
from herding_planner.caging.safe_moves import check_move
from herding_planner.planning.compiled_tree import nearest_by_herder_distances
from herding_planner.planning.maps import HerdingMap
from herding_planner.planning.planner_config import PlanResult
from herding_planner.planning.sheep_prediction import predict_sheep
from herding_planner.planning.team_motion import configuration_is_free, last_free_configuration
import numpy as np
from numpy.typing import ArrayLike

VARIANT = 'authors_code'


def cage_epsilon(herders: ArrayLike, threshold: float = 0.25) -> float:
    """
    Return half the largest persistence >= ``threshold`` of a hole, or 0 if there is none.

    Holes of the herders' alpha complex, in the squared-radius filtration: compiled
    (compiled_persistence.py), through gudhi where the kernel cannot decide.
    """
    points = np.ascontiguousarray(as_points(herders, 'herders'))
    status, persistence = largest_hole_persistence(points)
    if status != DONE:
        return cage_epsilon_reference(points, threshold)
    return persistence / 2.0 if persistence >= threshold else 0.0


def cage_epsilon_reference(herders: ArrayLike, threshold: float = 0.25) -> float:
    """``cage_epsilon`` from gudhi's persistence of the whole alpha complex (the reference)."""
    tree = gudhi.AlphaComplex(points=as_points(herders, 'herders')).create_simplex_tree()
    tree.compute_persistence()
    holes = tree.persistence_intervals_in_dimension(1)
    if len(holes) == 0:
        return 0.0
    persistence = holes[:, 1] - holes[:, 0]
    persistence = persistence[np.isfinite(persistence) & (persistence >= threshold)]
    return float(persistence.max()) / 2.0 if len(persistence) else 0.0


def deformation(c0: np.ndarray, c1: np.ndarray) -> float:
    """Return the largest herder displacement c0 -> c1 less the centroid's displacement."""
    moves = (c1 - c0) - (c1.mean(axis=0) - c0.mean(axis=0))
    return float(np.linalg.norm(moves, axis=1).max())


@dataclass(frozen=True)
class AuthorsCodeSettings:
    """
    The authors' defaults (their settings panel).

    Two near samples per pick, near discs of 0.1 epsilon, far translations over the whole room
    to the bounds.
    """

    threshold: float = 0.25
    near_samples: int = 2
    fraction_near: float = 0.1
    fraction_far: float = 1.0
    time_limit: float = 30.0  # wall seconds
    max_nodes: int = 1_000_000_000
    sheep_relaxation: float | None = None  # of the prediction; default 0.1 x the start's diameter
    sheep_spacing: float = 0.0


class AuthorsCodePlanner:
    """Plans with the authors' code's rule on one map (see the module docstring)."""

    def __init__(self, herding_map: HerdingMap, settings: AuthorsCodeSettings | None = None):
        self.map = herding_map
        self.workspace = herding_map.workspace
        self.settings = settings or AuthorsCodeSettings()

    def plan(
        self, herders: ArrayLike, sheep: ArrayLike, seed: int = 0, time_limit: float | None = None
    ) -> PlanResult:
        """
        Plan a path of herder configurations from ``herders`` (n, 2) to the goal.

        The result holds the sheep (m, 2) our prediction carries along it.
        """
        s = self.settings
        started = time.perf_counter()
        limit = s.time_limit if time_limit is None else time_limit
        rng = np.random.default_rng(seed)
        start = np.ascontiguousarray(as_points(herders, 'herders'))
        sheep = as_points(sheep, 'sheep')
        start_eps = cage_epsilon(start, s.threshold)
        if start_eps <= 0.0 or not self._free(start):
            return self._failure(
                'the start is not a valid state (no hole, or in collision)', started
            )
        self._bounds = np.array(self.workspace.extent, dtype=float)
        self._diameter = float(np.max(np.linalg.norm(start[:, None] - start[None], axis=-1)))
        configs = np.empty((1024,) + start.shape)
        configs[0] = start
        parent, eps = [-1], [start_eps]
        weights = np.empty(1024)  # prefix sums of the pick weights
        weights[0] = start_eps
        size, iterations, near_left, picked = 1, 0, 0, 0
        while time.perf_counter() - started < limit and size < s.max_nodes:
            iterations += 1
            if near_left == 0:
                picked = min(
                    int(np.searchsorted(weights[:size], rng.uniform() * weights[size - 1])),
                    size - 1,
                )
                near_left = s.near_samples if rng.uniform() <= 0.5 else 0
            if near_left > 0:
                near_left -= 1
                sample = self._sample(self._near, rng, configs[picked], eps[picked])
                if sample is None:
                    near_left = 0
                    continue
            else:
                sample = self._sample(self._far, rng, configs[picked])
                if sample is None:
                    continue
            near = nearest_by_herder_distances(configs, size, sample)
            reached, fraction = last_free_configuration(self.workspace, configs[near], sample)
            if fraction <= 0.0:
                continue
            reached_eps = cage_epsilon(reached, s.threshold)
            if reached_eps <= 0.0 or deformation(configs[near], reached) >= 0.5 * max(
                eps[near], reached_eps
            ):
                continue
            if size == len(configs):
                configs = np.concatenate([configs, np.empty_like(configs)])
                weights = np.concatenate([weights, np.empty_like(weights)])
            configs[size] = reached
            parent.append(near)
            eps.append(reached_eps)
            weights[size] = weights[size - 1] + reached_eps * (1 + size * size // 10_000)
            size += 1
            if self.map.contains_goal(reached).all():
                return self._success(configs, parent, size - 1, sheep, started, iterations, size)
        why = 'node budget spent' if size >= s.max_nodes else f'time out after {limit:.0f} s'
        return self._failure(
            f'{why} ({iterations} iterations, {size} nodes)', started, iterations, size
        )

    # ------------------------------------------------------------------ sampling

    def _free(self, config: np.ndarray) -> bool:
        return configuration_is_free(self.workspace, config)

    def _sample(self, draw, *arguments) -> np.ndarray | None:
        """Return a configuration ``draw(*arguments)``, a cage in free space, within 100 draws."""
        for _ in range(100):
            config = draw(*arguments)
            if self._free(config) and cage_epsilon(config, self.settings.threshold) > 1e-10:
                return config
        return None

    def _near(self, rng, config: np.ndarray, epsilon: float) -> np.ndarray:
        """
        Each herder moved uniformly in a disc.

        Formations wider than the start's accepted with probability exp(1 - 5 D / D_start),
        the disc grown by 10 % every ten rejections; after 100 the configuration itself.
        """
        n, radius = len(config), epsilon * self.settings.fraction_near
        for tries in range(1, 100):
            if tries % 10 == 0:
                radius *= 1.1
            angle, r = rng.uniform(0.0, 2.0 * np.pi, n), radius * np.sqrt(rng.uniform(size=n))
            out = config + np.c_[r * np.cos(angle), r * np.sin(angle)]
            width = float(np.max(np.linalg.norm(out[:, None] - out[None], axis=-1)))
            if width < 1e-10:
                continue
            if width <= self._diameter or rng.uniform() < np.exp(
                1.0 - 5.0 * width / self._diameter
            ):
                return out
        return config.copy()

    def _far(self, rng, config: np.ndarray) -> np.ndarray:
        """Translate the formation by a uniform fraction of its room to the bounds (clamped)."""
        xmin, ymin, xmax, ymax = self._bounds
        f = self.settings.fraction_far
        dx = rng.uniform(-(config[:, 0].min() - xmin), xmax - config[:, 0].max()) * f
        dy = rng.uniform(-(config[:, 1].min() - ymin), ymax - config[:, 1].max()) * f
        return np.clip(config + [dx, dy], [xmin, ymin], [xmax, ymax])

    # ------------------------------------------------------------------ results

    def _success(self, configs, parent, goal, sheep, started, iterations, size) -> PlanResult:
        chain = [goal]
        while parent[chain[-1]] >= 0:
            chain.append(parent[chain[-1]])
        path = configs[chain[::-1]].copy()
        relaxation = self.settings.sheep_relaxation
        relaxation = 0.1 * self._diameter if relaxation is None else relaxation
        flock = [sheep]
        for c0, c1 in zip(path[:-1], path[1:]):
            flock.append(predict_sheep(flock[-1], c0, c1, relaxation, self.settings.sheep_spacing))
        return PlanResult(
            True,
            '',
            path,
            np.array(flock),
            planning_time=time.perf_counter() - started,
            iterations=iterations,
            tree_size=size,
            variant=VARIANT,
        )

    def _failure(
        self, reason: str, started: float, iterations: int = 0, size: int = 0
    ) -> PlanResult:
        return PlanResult.failure(reason, started, VARIANT, iterations, size)


def proposition_2_breaks(
    configurations: np.ndarray, sheep: np.ndarray, herder_speed: float, sheep_speed: float
) -> int:
    """
    Count the steps of the path that break Proposition 2 for the sheep at their start.

    A step breaks it if the sheep are not caged there, or margin <= eps_s + 2 eps_r, judged
    through gudhi.
    """
    breaks = 0
    for k in range(len(configurations) - 1):
        c0 = configurations[k]
        move = check_move(
            c0,
            configurations[k + 1],
            sheep[k],
            herder_speed,
            sheep_speed,
            report=verify_cage_reference(c0, sheep[k]),
        )
        breaks += not move.safe
    return breaks
