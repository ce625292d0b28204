"""
Initial cage acquisition (paper section 6, Algorithms 1 and 2).

At time 0 every sheep is inside the smallest circle (centre c, radius r0) holding
them; moving at most v_s they stay inside the circle of radius r_sheep until
t_sheep = (r_sheep - r0) / v_s. The herders go straight, at v_r, to the vertices of a
regular k-gon inscribed in the caging circle (centre c, radius r_robots) with

    r_robots - r_sheep - d_CSM = r_robots sin(pi / k)                       (eq. 1)

so every point of the sheep circle is at least d_CSM farther from the nearest
vertex than the polygon's chain width r_robots sin(pi / k): once the herders are in
place the sheep are caged with margin >= d_CSM. A size r_sheep works if some
orientation of the polygon and some assignment of herders to its vertices
(the min-max assignment, VertRobAssignment) brings every herder in place by
t_sheep, with every target free and every straight path collision-free in the
workspace.

* :func:`acquire_smallest_cage` (Algorithm 1): a given team (all herders, or the
  first ``team_size`` chosen by the assignment), the smallest r_sheep that works.
* :func:`acquire_fewest_herders` (Algorithm 2): the fewest herders (3..n) for which
  some size works, then the smallest size for that number.

The search over r_sheep scans geometric steps up from r0 for the first size that
works and then bisects below it (the paper bisects on [0, field size] directly; the
scan keeps the bisection from stepping over a narrow window of working sizes between
"herders not in place in time" and "cage too big for the field").
Units: metres, seconds, metres per second, radians.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math

from herding_planner.caging import compiled_arrivals
from herding_planner.caging.assignment import bottleneck_assignment
from herding_planner.caging.cage_verification import CageReport, verify_cage
from herding_planner.caging.enclosing_circle import smallest_enclosing_circle
from herding_planner.caging.points import as_points, non_negative, positive
from herding_planner.caging.potential import DEFAULT_POTENTIAL, DistancePotential
from herding_planner.planning.workspace import Workspace
import numpy as np
from numpy.typing import ArrayLike

_SCAN_STEPS = 64
_NO_EDGES = np.zeros((0, 4))


@dataclass(frozen=True)
class AcquisitionProblem:
    """The inputs shared by both algorithms."""

    herders: np.ndarray  # (n, 2) current herder positions [m]
    sheep: np.ndarray  # (m, 2) current sheep positions [m]
    sheep_speed: float  # v_s [m/s]
    herder_speed: float  # v_r [m/s]
    safety_margin: float  # d_CSM [m]
    workspace: Workspace | None = None
    orientations: int = 64  # polygon orientations tried per size, over one symmetry period
    tolerance: float = 1e-3  # bisection stops when the size bracket is this narrow [m]
    potential: DistancePotential = DEFAULT_POTENTIAL

    def __post_init__(self):
        object.__setattr__(self, 'herders', as_points(self.herders, 'herders'))
        object.__setattr__(self, 'sheep', as_points(self.sheep, 'sheep'))
        if len(self.sheep) == 0:
            raise ValueError('sheep: cage acquisition needs at least one sheep')
        non_negative(self.sheep_speed, 'sheep_speed')
        positive(self.herder_speed, 'herder_speed')
        positive(self.safety_margin, 'safety_margin')
        positive(self.tolerance, 'tolerance')
        if int(self.orientations) < 1:
            raise ValueError(f'orientations must be >= 1, got {self.orientations}')


@dataclass(frozen=True)
class Acquisition:
    """A planned cage acquisition, or why there is none (``feasible`` False)."""

    feasible: bool
    reason: str = ''
    herders: tuple[int, ...] = ()  # herder indices, one per target
    starts: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    targets: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    arrival_time: float = math.nan  # when the last herder is in place [s]
    herder_speed: float = math.nan  # v_r [m/s]
    sheep_centre: np.ndarray = field(default_factory=lambda: np.full(2, np.nan))
    sheep_radius0: float = math.nan  # r0: sheep circle now [m]
    sheep_radius: float = math.nan  # r_sheep the cage was sized for [m]
    cage_radius: float = math.nan  # r_robots [m]
    orientation: float = math.nan  # of the polygon's first vertex [rad]
    verification: CageReport | None = None  # targets vs. points of the reachable sheep disc

    @property
    def team_size(self) -> int:
        return len(self.herders)

    def positions_at(self, t: float) -> np.ndarray:
        """Herder positions at time t on the straight-line trajectories at v_r [m]."""
        delta = self.targets - self.starts
        length = np.linalg.norm(delta, axis=1)
        travelled = np.minimum(length, self.herder_speed * max(0.0, t))
        with np.errstate(invalid='ignore', divide='ignore'):
            unit = np.where(length[:, None] > 0, delta / length[:, None], 0.0)
        return self.starts + unit * travelled[:, None]

    def trajectories(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Return (times (T,), positions (T, k, 2)), sampled every dt until the arrival."""
        positive(dt, 'dt')
        times = np.append(np.arange(0.0, self.arrival_time, dt), self.arrival_time)
        return times, np.stack([self.positions_at(t) for t in times])


def caging_circle_radius(sheep_radius: float, safety_margin: float, team_size: int) -> float:
    """r_robots from eq. (1): r_robots - r_sheep - d_CSM = r_robots sin(pi/k)."""
    if team_size < 3:
        raise ValueError(f'a cage needs at least 3 herders, got {team_size}')
    return (sheep_radius + safety_margin) / (1.0 - math.sin(math.pi / team_size))


def polygon_vertices(
    centre: ArrayLike, radius: float, team_size: int, orientations: np.ndarray
) -> np.ndarray:
    """Vertices (K, k, 2) of the regular k-gons of the given orientations [rad]."""
    x, y = np.asarray(centre, dtype=float)
    return compiled_arrivals.polygon_vertices(
        float(x),
        float(y),
        float(radius),
        np.ascontiguousarray(orientations, dtype=float).reshape(-1),
        int(team_size),
    )


class _Sizer:
    """Feasibility of one team size at a given sheep-circle radius."""

    def __init__(self, problem: AcquisitionProblem, team_size: int, centre: np.ndarray, r0: float):
        self.p = problem
        self.k = team_size
        self.centre = centre
        self.r0 = r0
        period = 2.0 * np.pi / team_size  # a regular k-gon repeats itself every 2 pi / k
        self.orientations = (
            np.arange(int(problem.orientations)) * period / int(problem.orientations)
        )
        # A writeable copy in C order: another array type would compile the kernels anew.
        self.herders = np.array(problem.herders, dtype=float, order='C')

    def times(self, r_sheep: float) -> tuple[np.ndarray, np.ndarray, float]:
        """Return vertices (K,k,2), arrivals (K,n,k; inf where forbidden) and t_sheep."""
        p = self.p
        r_rob = caging_circle_radius(r_sheep, p.safety_margin, self.k)
        vertices = polygon_vertices(self.centre, r_rob, self.k, self.orientations)
        t_sheep = (r_sheep - self.r0) / p.sheep_speed if p.sheep_speed > 0 else math.inf
        # With sheep that never move any arrival time will do, but a forbidden pair (inf) not.
        t_sheep = min(t_sheep, np.finfo(float).max)
        ws = p.workspace
        times = compiled_arrivals.arrival_times(
            self.herders,
            vertices,
            float(p.herder_speed),
            float(t_sheep),
            _NO_EDGES if ws is None else ws.walls,
            _NO_EDGES if ws is None else ws.region_edges,
            0.0 if ws is None else float(ws.robot_radius),
            ws is not None and not ws.convex,
        )
        return vertices, times, t_sheep

    def works(self, r_sheep: float) -> bool:
        _, times, t_sheep = self.times(r_sheep)
        return compiled_arrivals.some_orientation_within(times, t_sheep)

    def smallest_working_radius(self, r_max: float) -> float | None:
        # Geometric steps: fine just above r0, where a narrow window of sizes can lie
        # between "herders not yet in place" and "cage too big for the field".
        span = max(r_max - self.r0, 2 * self.p.tolerance)
        grid = self.r0 + np.geomspace(self.p.tolerance, span, _SCAN_STEPS)
        previous = self.r0
        for r in grid:
            if self.works(r):
                lo, hi = previous, r
                while hi - lo > self.p.tolerance:
                    mid = 0.5 * (lo + hi)
                    if self.works(mid):
                        hi = mid
                    else:
                        lo = mid
                return hi
            previous = r
        return None

    def plan(self, r_sheep: float) -> Acquisition | None:
        """Return the fastest orientation and assignment at this size (t_rob^opt), verified."""
        vertices, times, t_sheep = self.times(r_sheep)
        best = None
        for o in range(len(vertices)):
            found = bottleneck_assignment(times[o])
            if (
                found is not None
                and found[2] <= t_sheep
                and (best is None or found[2] < best[1][2])
            ):
                best = (o, found)
        if best is None:
            return None
        o, (rows, cols, t_arrive) = best
        order = np.argsort(cols)
        targets = vertices[o][cols[order]]
        return Acquisition(
            feasible=True,
            herders=tuple(int(i) for i in rows[order]),
            starts=self.p.herders[rows[order]].copy(),
            targets=targets,
            arrival_time=float(t_arrive),
            herder_speed=self.p.herder_speed,
            sheep_centre=self.centre.copy(),
            sheep_radius0=self.r0,
            sheep_radius=float(r_sheep),
            cage_radius=caging_circle_radius(r_sheep, self.p.safety_margin, self.k),
            orientation=float(self.orientations[o]),
        )


def _verified(plan: Acquisition, problem: AcquisitionProblem) -> Acquisition:
    """
    Check the plan with the caging core against the disc the sheep can have reached.

    By the time the last herder arrives the sheep are inside the disc of radius
    r0 + v_s t_arrival <= r_sheep about c. Its rim points in the directions of the
    polygon's vertices are the nearest to the herders, so with those directions
    sampled (and 8 more per side) every such point must be caged with margin
    >= d_CSM up to rounding.
    """
    k = plan.team_size
    reach = plan.sheep_radius0 + problem.sheep_speed * plan.arrival_time
    directions = 8 * k
    # Align the rim samples with the vertex directions.
    angles = plan.orientation + 2.0 * np.pi * np.arange(directions) / directions
    rim = plan.sheep_centre + reach * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    samples = np.vstack([plan.sheep_centre[None, :], rim, problem.sheep])
    report = verify_cage(plan.targets, samples, problem.potential)
    expected = problem.safety_margin - 1e-9 * max(1.0, plan.cage_radius)
    if not report.all_caged or report.min_margin < expected:
        bad = next((s for s in report.sheep if not s.caged or s.margin < expected))
        return Acquisition(
            False,
            reason=(
                'the planned cage failed verification against the reachable sheep disc: '
                f'{bad.reason or f"margin {bad.margin:.3g} m < d_CSM"}'
            ),
            verification=report,
        )
    return Acquisition(**{**plan.__dict__, 'verification': report})


def _radius_limit(
    problem: AcquisitionProblem, centre: np.ndarray, r0: float, team_size: int
) -> float | None:
    """Return a sheep-circle radius past which looking further is pointless."""
    if problem.workspace is not None:
        return r0 + problem.workspace.diameter
    if problem.sheep_speed == 0:
        far = float(np.max(np.linalg.norm(problem.herders - centre, axis=1)))
        return r0 + far + problem.safety_margin + 1.0
    # Without bounds: the farthest herder needs (D + r_robots) / v_r, the sheep allow
    # (r - r0) / v_s, and r_robots grows like r / (1 - sin(pi/k)).
    shrink = 1.0 - math.sin(math.pi / team_size)
    slope = 1.0 / problem.sheep_speed - 1.0 / (shrink * problem.herder_speed)
    if slope <= 0:
        return None
    far = float(np.max(np.linalg.norm(problem.herders - centre, axis=1)))
    need = (
        far / problem.herder_speed
        + problem.safety_margin / (shrink * problem.herder_speed)
        + r0 / problem.sheep_speed
    )
    return need / slope * 1.05 + problem.tolerance


def _acquire(problem: AcquisitionProblem, team_size: int) -> Acquisition:
    centre, r0 = smallest_enclosing_circle(problem.sheep)
    if team_size > len(problem.herders):
        return Acquisition(
            False, reason=f'{team_size} herders wanted, {len(problem.herders)} available'
        )
    r_max = _radius_limit(problem, centre, r0, team_size)
    if r_max is None:
        return Acquisition(
            False,
            reason=(
                f'the sheep spread faster than a {team_size}-herder cage can close around them '
                f'(v_s / v_r = {problem.sheep_speed / problem.herder_speed:.3g} >= 1 - '
                f'sin(pi/{team_size}))'
            ),
        )
    sizer = _Sizer(problem, team_size, centre, r0)
    r_sheep = sizer.smallest_working_radius(r_max)
    if r_sheep is None:
        why = (
            'no polygon orientation has every vertex free in the workspace and every herder '
            'in place in time'
            if problem.workspace is not None
            else 'no assignment brings every herder in place before the sheep can spread further'
        )
        return Acquisition(
            False, reason=f'{team_size} herders: {why} (sheep circle up to {r_max:.3g} m)'
        )
    plan = sizer.plan(r_sheep)
    if plan is None:  # the bisection's bracket end always has a plan; keep the reason honest
        return Acquisition(
            False, reason=f'{team_size} herders: no assignment at r_sheep = {r_sheep:.3g} m'
        )
    return _verified(plan, problem)


def acquire_smallest_cage(
    problem: AcquisitionProblem, team_size: int | None = None
) -> Acquisition:
    """Algorithm 1: the smallest cage a team of ``team_size`` (default: all) herders can form."""
    k = len(problem.herders) if team_size is None else int(team_size)
    if k < 3:
        return Acquisition(False, reason=f'a cage needs at least 3 herders, {k} given')
    return _acquire(problem, k)


def acquire_fewest_herders(problem: AcquisitionProblem) -> Acquisition:
    """Algorithm 2: the fewest herders (3..n) that can cage the sheep, then the smallest cage."""
    n = len(problem.herders)
    if n < 3:
        return Acquisition(False, reason=f'a cage needs at least 3 herders, {n} available')
    reasons = []
    for k in range(3, n + 1):
        result = _acquire(problem, k)
        if result.feasible:
            return result
        reasons.append(result.reason)
    return Acquisition(
        False,
        reason='no team of 3..'
        + str(n)
        + ' herders can cage the sheep: '
        + '; '.join(reasons[-2:]),
    )
