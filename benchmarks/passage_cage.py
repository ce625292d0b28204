"""
The widest cage a team can hold about a flock at the tightest place of its way to the goal.

Is a passage beyond a team, or beyond the cages the planner draws there?

    scripts/run_benchmark.sh passage_cage [--map lab_clutter] [--herders 6] [--sheep 2]
        [--at X Y] [--starts 30] [--seed 0]

The place is the point of least clearance on the flock's guidance path from the campaign's
start (scenario.default_start), or ``--at``. The flock stands there with its sheep the
planner's spacing (0.3 m) apart, the herders in the free space of the mission's planning map
(obstacles grown by the robot radius and the step slack) and two robot radii apart. Two
cages are compared by their margin (cage_verification: a sheep's distance to its nearest
herder less half its caging chain's longest segment):

* the widest regular ring *inside* the passage: centred on the flock, its radius the
  clearance there, turned to its best angle;
* the widest cage found by a local search (scipy's Powell method over herders and sheep)
  from ``--starts`` rings of 0.55-1.0 m radius, herders inside an obstacle moved to its
  nearest free point. Its herders may stand on the far sides of the passage's obstacles:
  the cage check counts the herders only, and the obstacles stop the sheep where the chain
  crosses them.

Prints both margins and the wider cage's herders and sheep. Metres.
"""

from __future__ import annotations

import argparse
import math
from typing import NamedTuple

from herding_planner.caging.cage_verification import cage_margin
from herding_planner.mission.phase_scheduler import MissionConfig, MissionScheduler
from herding_planner.planning.guidance import clearance_grid, guidance_path
from herding_planner.planning.maps import map_from_spec
from herding_sheep_sim.scenario import default_start
from herding_sheep_sim.sheep_behaviours import FlockSettings
import numpy as np
from scipy.optimize import minimize
import shapely

SHEEP_SPACING = FlockSettings().spacing  # [m], the simulated sheep's, as the planner's


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.strip().split('\n\n')[0])
    parser.add_argument('--map', default='lab_clutter')
    parser.add_argument('--herders', type=int, default=6)
    parser.add_argument('--sheep', type=int, default=2)
    parser.add_argument('--at', type=float, nargs=2, metavar=('X', 'Y'))
    parser.add_argument('--starts', type=int, default=30, help='rings the search starts from')
    parser.add_argument('--seed', type=int, default=0)
    return parser.parse_args(argv)


def tightest_point(herding_map, workspace, herders, sheep) -> tuple[np.ndarray, float]:
    """Return the point of least clearance on the flock's guidance path, and its clearance."""
    diameter = float(np.max(np.linalg.norm(herders[:, None] - herders[None], axis=-1)))
    grid = clearance_grid(workspace)
    path = guidance_path(grid, sheep.mean(axis=0), herding_map.goal, 0.0, 0.5 * diameter)
    if path is None:
        raise SystemExit('no free path for the flock to the goal region')
    k = int(np.argmin(path.clearance))
    return path.points[k], float(path.clearance[k])


class CageSearch:
    """The margin of a cage about a flock at ``centre``, less penalties for broken limits."""

    def __init__(self, free, centre, herders: int, sheep: int, robot_radius: float):
        self.free, self.centre, self.n, self.m = free, centre, herders, sheep
        self.robot_radius = robot_radius
        shapely.prepare(free)

    def split(self, x):
        cut = 2 * self.n
        return x[:cut].reshape(self.n, 2), x[cut:].reshape(self.m, 2)

    def penalty(self, herders, sheep) -> float:
        blocked = ~shapely.contains_xy(self.free, herders[:, 0], herders[:, 1])
        total = 10.0 * float(np.sum(blocked)) + 5.0 * float(
            np.linalg.norm(sheep.mean(axis=0) - self.centre)
        )
        for points, least in ((sheep, SHEEP_SPACING), (herders, 2.0 * self.robot_radius)):
            gaps = np.linalg.norm(points[:, None] - points[None], axis=-1)
            gaps = gaps[np.triu_indices(len(points), 1)]
            total += 10.0 * float(np.sum(np.maximum(least - gaps, 0.0)))
        return total

    def cost(self, x) -> float:
        herders, sheep = self.split(x)
        caged, margin = cage_margin(herders, sheep)
        if not math.isfinite(margin):
            margin = -1.0
        elif not caged:
            margin = min(margin, 0.0) - 0.5
        return -margin + self.penalty(herders, sheep)

    def flock(self, turn: float) -> np.ndarray:
        if self.m == 1:
            return self.centre[None].copy()
        radius = SHEEP_SPACING / (2.0 * math.sin(math.pi / self.m)) + 1e-3
        angles = turn + 2.0 * math.pi * np.arange(self.m) / self.m
        return self.centre + radius * np.c_[np.cos(angles), np.sin(angles)]

    def ring(self, radius: float, turn: float) -> np.ndarray:
        angles = turn + 2.0 * math.pi * np.arange(self.n) / self.n
        return self.centre + radius * np.c_[np.cos(angles), np.sin(angles)]

    def onto_free(self, herders) -> np.ndarray:
        out = herders.copy()
        for i, point in enumerate(shapely.points(herders)):
            if not self.free.contains(point):
                line = shapely.shortest_line(self.free, point)
                near = np.array(shapely.get_coordinates(line)[0])
                inward = near - herders[i]
                out[i] = near + 0.01 * inward / max(np.linalg.norm(inward), 1e-9)
        return out

    def widest_ring_inside(self, clearance: float) -> tuple[float, np.ndarray, np.ndarray]:
        best = (-math.inf, None, None)
        for turn in np.linspace(0.0, 2.0 * math.pi / self.n, 24, endpoint=False):
            herders = self.ring(clearance, turn)
            for flock_turn in np.linspace(0.0, math.pi, 12, endpoint=False):
                sheep = self.flock(flock_turn)
                margin = -self.cost(np.r_[herders.ravel(), sheep.ravel()])
                if margin > best[0]:
                    best = (margin, herders, sheep)
        return best

    def widest_cage(self, starts: int, rng) -> tuple[float, np.ndarray, np.ndarray]:
        best = (math.inf, None)
        for _ in range(starts):
            herders = self.onto_free(
                self.ring(rng.uniform(0.55, 1.0), rng.uniform(0.0, 2.0 * math.pi))
            )
            x = np.r_[herders.ravel(), self.flock(rng.uniform(0.0, 2.0 * math.pi)).ravel()]
            for _ in range(3):  # Powell restarted: the margin is only piecewise smooth
                x = minimize(
                    self.cost, x, method='Powell', options={'maxfev': 20000, 'xtol': 1e-5}
                ).x
            value = self.cost(x)
            if value < best[0]:
                best = (value, x)
        herders, sheep = self.split(best[1])
        return -best[0], herders, sheep


class PassageCages(NamedTuple):
    centre: np.ndarray  # [m]
    clearance: float  # [m] of herder centres at the centre
    inside: tuple[float, np.ndarray, np.ndarray]  # margin [m], herders, sheep
    widest: tuple[float, np.ndarray, np.ndarray]
    penalty: float  # of the widest cage's broken limits; 0 when it keeps them all
    free: shapely.Geometry  # where herder centres may stand


def measure(args) -> PassageCages:
    herding_map = map_from_spec(args.map)
    planning_map = MissionScheduler(herding_map, args.herders, MissionConfig()).planning_map
    workspace = planning_map.workspace
    herders, sheep = default_start(herding_map, args.herders, args.sheep)
    if args.at is not None:
        centre = np.array(args.at, dtype=float)
        clearance = float(clearance_grid(workspace).clearance_at(centre)[0])
    else:
        centre, clearance = tightest_point(planning_map, workspace, herders, sheep)
    search = CageSearch(workspace.free, centre, args.herders, args.sheep, workspace.robot_radius)
    inside = search.widest_ring_inside(clearance)
    widest = search.widest_cage(args.starts, np.random.default_rng(args.seed))
    return PassageCages(
        centre, clearance, inside, widest, search.penalty(widest[1], widest[2]), workspace.free
    )


def main(argv=None) -> int:
    args = parse_args(argv)
    found = measure(args)
    centre = found.centre
    print(
        f'{args.map}: {args.herders} herders, {args.sheep} sheep {SHEEP_SPACING} m apart, at '
        f'({centre[0]:.2f}, {centre[1]:.2f}) m, clearance {found.clearance:.3f} m'
    )
    print(f'  widest regular ring inside the passage: margin {found.inside[0]:.3f} m')
    print(
        f'  widest cage found ({args.starts} starts): margin {found.widest[0]:.3f} m'
        + ('' if found.penalty == 0 else f' (limits broken, penalty {found.penalty:.3f})')
    )
    print(f'    herders {np.round(found.widest[1], 3).tolist()}')
    print(f'    sheep   {np.round(found.widest[2], 3).tolist()}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
