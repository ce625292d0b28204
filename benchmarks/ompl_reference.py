"""
OMPL's RRT with our state and edge checks: the C++ reference rows of ``planner_throughput``.

OMPL (the ``ompl`` wheel on PyPI, an optional benchmark dependency, not in requirements.txt:
``.venv/bin/pip install ompl==2.0.1``) grows its RRT in C++ over R^2n, the herders' positions,
within the map's bounds, and calls back into Python for every check:

* a state is valid when every herder may stand there (compiled_motion.point_free), no two
  herders overlap, and every sheep is caged with at least the planner's ``min_margin``; the
  sheep are the start's, carried with the formation's centroid (the first half of our
  planner's prediction; it has no settling, which needs the parent state);
* ``edges='states'``: OMPL's own motion check, the state check along the motion at OMPL's
  default resolution (one check at the end for steps this short): the setting in which the
  issue measured OMPL with a gudhi cage check;
* ``edges='proposition2'``: our planner's edge rule as well: the end state is valid, the team's
  straight motion is free (compiled_motion.motion_free) and Proposition 2 holds at full herder
  speed with the planner's step slack, margin(c0) - slack > (v_s / v_r + 2) eps_r;
* OMPL's range is the displacement that Proposition 2 allows from the start's margin (times the
  planner's ``step_fraction``), so that a tree that grows at all can grow from its root;
* the goal: every sheep (and with ``goal_test`` sheep_and_herders every herder) in the goal.

A run ends when the tree has ``max_nodes`` nodes (valid motions: RRT adds one per valid motion),
finds a path, or after ``seconds``. The rates include the checks' Python calls: they are what a
C++ planner reaches with our checks behind a Python boundary, not OMPL's speed on its own.
"""

from __future__ import annotations

import time

from herding_planner.caging.cage_verification import cage_margin
from herding_planner.caging.safe_moves import is_safe_step
from herding_planner.planning import compiled_motion
from herding_planner.planning.compiled_extension import largest_displacement
from herding_planner.planning.team_motion import robots_apart
import numpy as np

try:
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou
except ImportError:  # the row is optional
    ob = og = ou = None
else:
    ou.setLogLevel(ou.LogLevel.LOG_WARN)
    # OMPL seeds every generator from one process-wide seed, settable only before the first
    # generator exists: the runs of one process repeat as a sequence.
    ou.RNG.setSeed(1)


def available() -> bool:
    return ob is not None


class _TeamChecks:
    """The state, motion and goal tests of one planning problem (see the module docstring)."""

    def __init__(self, herding_map, config, herders, sheep):
        ws = herding_map.workspace
        self.map = herding_map
        self.walls, self.region = ws.walls, ws.region_edges
        self.radius = float(ws.robot_radius)
        self.n = len(herders)
        self.start_centroid = herders.mean(axis=0)
        self.start_sheep = np.ascontiguousarray(sheep, dtype=float)
        self.min_margin = float(config.min_margin)
        self.slack = float(config.step_slack)
        self.speed_ratio = float(config.sheep_speed / config.herder_speed)
        self.herders_in_goal = config.goal_test == 'sheep_and_herders'
        self.no_grid = np.zeros((0, 0))
        self.nodes = 0  # valid motions under the Proposition 2 rule
        self.calls = 0  # state and motion checks

    def config(self, state) -> np.ndarray:
        return np.array([state[i] for i in range(2 * self.n)]).reshape(self.n, 2)

    def sheep(self, c: np.ndarray) -> np.ndarray:
        return self.start_sheep + (c.mean(axis=0) - self.start_centroid)

    def margin(self, c: np.ndarray) -> float:
        caged, margin = cage_margin(c, self.sheep(c))
        return margin if caged else -np.inf

    def state(self, c: np.ndarray) -> bool:
        self.calls += 1
        return self.valid(c)

    def valid(self, c: np.ndarray) -> bool:
        for x, y in c:
            if not compiled_motion.point_free(x, y, self.walls, self.region, self.radius):
                return False
        return robots_apart(c, self.radius) and self.margin(c) >= self.min_margin

    def motion(self, c0: np.ndarray, c1: np.ndarray) -> bool:
        self.calls += 1
        eps_r = largest_displacement(c0, c1)
        if not is_safe_step(self.margin(c0) - self.slack, eps_r, self.speed_ratio * eps_r):
            return False
        if not self.valid(c1):
            return False
        if not compiled_motion.motion_free(
            c0, c1, self.walls, self.radius, self.no_grid, 0.0, 0.0, 1.0
        ):
            return False
        self.nodes += 1
        return True

    def in_goal(self, c: np.ndarray) -> bool:
        points = np.vstack([self.sheep(c), c]) if self.herders_in_goal else self.sheep(c)
        return bool(self.map.contains_goal(points).all())


EDGE_RULES = ('states', 'proposition2')


def plan(
    herding_map, config, herders, sheep, max_nodes: int, seconds: float, edges: str
) -> dict:
    """
    Run OMPL's RRT once from (herders, sheep).

    Return seconds, tree nodes, checks made and whether it found a path.
    """
    herders = np.ascontiguousarray(herders, dtype=float)
    checks = _TeamChecks(herding_map, config, herders, sheep)
    n = len(herders)
    space = ob.RealVectorStateSpace(2 * n)
    bounds = ob.RealVectorBounds(2 * n)
    xmin, ymin, xmax, ymax = herding_map.workspace.extent
    for i in range(n):
        bounds.setLow(2 * i, xmin)
        bounds.setHigh(2 * i, xmax)
        bounds.setLow(2 * i + 1, ymin)
        bounds.setHigh(2 * i + 1, ymax)
    space.setBounds(bounds)
    info = ob.SpaceInformation(space)
    info.setStateValidityChecker(lambda state: checks.state(checks.config(state)))

    class MotionCheck(ob.MotionValidator):

        def checkMotion(self, s1, s2, *rest):  # noqa: N802 (OMPL's name)
            return checks.motion(checks.config(s1), checks.config(s2))

    if edges == 'proposition2':
        validator = MotionCheck(info)
        info.setMotionValidator(validator)
    elif edges != 'states':
        raise ValueError(f'edges must be one of {EDGE_RULES}, got {edges!r}')
    info.setup()
    motions = info.getMotionValidator()

    class InGoal(ob.GoalRegion):

        def distanceGoal(self, state):  # noqa: N802 (OMPL's name)
            return 0.0 if checks.in_goal(checks.config(state)) else 1.0

    problem = ob.ProblemDefinition(info)
    start = space.allocState()
    for i, value in enumerate(herders.reshape(-1)):
        start[i] = float(value)
    problem.addStartState(start)
    goal = InGoal(info)
    goal.setThreshold(0.5)
    problem.setGoal(goal)
    planner = og.RRT(info)
    start_margin = checks.margin(herders)
    planner.setRange(
        max(1e-6, config.step_fraction * (start_margin - config.step_slack))
        / (2.0 + checks.speed_ratio)
    )
    planner.setProblemDefinition(problem)
    planner.setup()
    started = time.perf_counter()

    def nodes() -> int:
        return checks.nodes if edges == 'proposition2' else motions.getValidMotionCount()

    done = ob.plannerOrTerminationCondition(
        ob.timedPlannerTerminationCondition(seconds),
        ob.PlannerTerminationCondition(lambda: nodes() >= max_nodes),
    )
    planner.solve(done)
    elapsed = time.perf_counter() - started
    return {
        'seconds': elapsed,
        'nodes': nodes() + 1,  # with the root
        'checks': checks.calls,
        'success': bool(problem.hasExactSolution()),
    }
