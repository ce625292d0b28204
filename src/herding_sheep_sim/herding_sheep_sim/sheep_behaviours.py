"""
Where a sheep goes: the paper's sheep models and a plug-in point for others (no ROS).

Per phase (herding_msgs/Phase numbers):

* herders still (REPULSION, HOLDING, IDLE, DONE): the paper's repulsion, eq. (6): straight
  away from the closest herder at v = v_R / (1 + exp(-1/d)), d the distance to it [m].
  The sheep never lets its distance to the nearest herder shrink (the paper's
  assumption for this phase): where two herders are about equally near it moves away
  from both, and if no direction keeps the distance it stands still.
* herders moving (HERDING, ACQUIRING): the sheep's *herding behaviour*, at most v_s:
  ``wander`` (a random heading held for a random while, at constant v_s), ``escape``
  (straight for the weakest point of its cage: the midpoint of the longest edge of its
  caging chain), ``away_from_goal`` (straight away from the goal region's centre), or
  any class given as ``module:Class`` (see :class:`HerdingBehaviour`).

Sheep keep ``spacing`` from each other and stay clear of obstacles: a move that would
break either slides around the neighbour it presses against, or along one axis, or is
cancelled. Metres, seconds.
"""

from __future__ import annotations

from dataclasses import dataclass
import importlib
import math

from herding_common.phase import MOVING_PHASES
from herding_planner.caging.cage_verification import verify_cage
from herding_planner.planning.maps import HerdingMap
import numpy as np
import shapely


@dataclass(frozen=True)
class FlockSettings:
    herding_speed: float = 0.08  # v_s^H [m/s]
    repulsion_speed: float = 0.2  # v_R of eq. (6) [m/s]
    spacing: float = 0.3  # sheep keep this far apart (centre to centre) [m]
    robot_radius: float = 0.12  # sheep are discs of this radius [m]

    def __post_init__(self):
        for name in ('herding_speed', 'repulsion_speed', 'spacing'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f'{name} must be a number >= 0, got {value!r}')


@dataclass(frozen=True)
class SheepView:
    """What one sheep knows at one instant (world frame, metres, seconds)."""

    index: int  # this sheep's row in ``sheep``
    sheep: np.ndarray  # (m, 2) every sheep, this one included
    herders: np.ndarray  # (n, 2)
    time: float
    dt: float  # until the next decision

    @property
    def position(self) -> np.ndarray:
        return self.sheep[self.index]


class HerdingBehaviour:
    """
    Base of a herding-phase behaviour. Subclass it and name it as ``module:Class``.

    ``velocity`` returns the world-frame velocity (vx, vy) [m/s] the sheep wants while
    the herders move; it is capped at ``settings.herding_speed`` (the bound the
    planner's safety argument assumes) and kept clear of obstacles and other sheep.
    """

    def __init__(
        self, name: str, herding_map: HerdingMap, settings: FlockSettings, rng: np.random.Generator
    ):
        self.name, self.map, self.settings, self.rng = name, herding_map, settings, rng

    def velocity(self, view: SheepView) -> np.ndarray:
        raise NotImplementedError


class Wander(HerdingBehaviour):
    """
    Walk a random heading at constant v_s.

    The heading is redrawn after an exponential while (mean 2 s) or when the sheep is
    blocked.
    """

    mean_hold = 2.0  # [s]

    def __init__(self, *args):
        super().__init__(*args)
        self.heading = float(self.rng.uniform(-math.pi, math.pi))
        self.until = -math.inf

    def velocity(self, view: SheepView) -> np.ndarray:
        if view.time >= self.until:
            self.redraw(view.time)
        return self.settings.herding_speed * np.array(
            [math.cos(self.heading), math.sin(self.heading)]
        )

    def redraw(self, now: float) -> None:
        self.heading = float(self.rng.uniform(-math.pi, math.pi))
        self.until = now + float(self.rng.exponential(self.mean_hold))


class Escape(HerdingBehaviour):
    """Straight for the weakest point of the sheep's current cage at v_s."""

    def velocity(self, view: SheepView) -> np.ndarray:
        report = verify_cage(view.herders, view.position[None, :])
        cage = report.sheep[0]
        if cage.weakest_segment is not None:
            i, j = cage.weakest_segment
            target = 0.5 * (view.herders[i] + view.herders[j])
        else:  # not caged: run from the herders
            target = 2 * view.position - view.herders.mean(axis=0)
        return _towards(view.position, target, self.settings.herding_speed)


class AwayFromGoal(HerdingBehaviour):
    """Straight away from the centre of the goal region at v_s."""

    def velocity(self, view: SheepView) -> np.ndarray:
        goal = np.asarray(self.map.goal.centroid.coords[0])
        return _towards(view.position, 2 * view.position - goal, self.settings.herding_speed)


BUILT_IN = {'wander': Wander, 'escape': Escape, 'away_from_goal': AwayFromGoal}


def behaviour_class(mode: str) -> type:
    """Return a built-in mode's class, or the class named by ``module:Class``."""
    if mode in BUILT_IN:
        return BUILT_IN[mode]
    if ':' not in mode:
        raise ValueError(
            f'unknown sheep mode {mode!r}: use one of {sorted(BUILT_IN)} or module:Class'
        )
    module_name, _, class_name = mode.partition(':')
    try:
        cls = getattr(importlib.import_module(module_name), class_name)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f'sheep mode {mode!r}: cannot load it ({exc})') from None
    if not (isinstance(cls, type) and callable(getattr(cls, 'velocity', None))):
        raise ValueError(f'sheep mode {mode!r} is not a class with a velocity(view) method')
    return cls


def _towards(position, target, speed: float) -> np.ndarray:
    delta = np.asarray(target, dtype=float) - position
    norm = float(np.hypot(*delta))
    return np.zeros(2) if norm < 1e-9 else delta * (speed / norm)


def repulsion_speed(distance: float, v_repulsion: float) -> float:
    """Eq. (6): v = v_R / (1 + exp(-1/d))."""
    if distance <= 0:
        return v_repulsion
    return v_repulsion / (1.0 + math.exp(-1.0 / distance))


class Flock:
    """Every sheep's velocity command for one instant."""

    def __init__(
        self,
        names: list[str],
        modes: list[str],
        herding_map: HerdingMap,
        settings: FlockSettings = FlockSettings(),
        seed: int = 0,
    ):
        if len(modes) == 1:
            modes = modes * len(names)
        if len(modes) != len(names):
            raise ValueError(
                f'{len(names)} sheep but {len(modes)} modes: give one mode, or one per sheep'
            )
        self.names, self.modes, self.map, self.settings = (
            list(names),
            list(modes),
            herding_map,
            settings,
        )
        seeds = np.random.SeedSequence(seed).spawn(len(names))
        self.behaviours = [
            behaviour_class(mode)(name, herding_map, settings, np.random.default_rng(s))
            for name, mode, s in zip(names, modes, seeds)
        ]
        free = herding_map.workspace.bounds.buffer(-settings.robot_radius)
        if herding_map.workspace.obstacles:
            free = free.difference(
                shapely.union_all(herding_map.workspace.obstacles).buffer(settings.robot_radius)
            )
        shapely.prepare(free)
        self._free = free

    def velocities(
        self, phase: int | None, sheep: np.ndarray, herders: np.ndarray, time: float, dt: float
    ) -> np.ndarray:
        """(m, 2) world-frame velocities [m/s]; zero before the first phase flag."""
        out = np.zeros((len(sheep), 2))
        if phase is None or len(herders) == 0:
            return out
        for i in range(len(sheep)):
            if phase in MOVING_PHASES:
                view = SheepView(i, sheep, herders, time, dt)
                wanted = np.asarray(self.behaviours[i].velocity(view), dtype=float).reshape(2)
                if not np.isfinite(wanted).all():
                    raise ValueError(
                        f'behaviour {self.modes[i]} of {self.names[i]} returned {wanted}'
                    )
                speed = float(np.hypot(*wanted))
                if speed > self.settings.herding_speed:
                    wanted *= self.settings.herding_speed / speed
                out[i] = self._keep_clear(i, sheep, wanted, dt, herders=None)
                if not out[i].any() and isinstance(self.behaviours[i], Wander) and wanted.any():
                    self.behaviours[i].redraw(time)  # blocked: pick another heading
            else:
                out[i] = self._repulsion(i, sheep, herders, dt)
        return out

    def _repulsion(self, i: int, sheep: np.ndarray, herders: np.ndarray, dt: float) -> np.ndarray:
        y = sheep[i]
        away = y - herders
        d = np.hypot(away[:, 0], away[:, 1])
        nearest = float(d.min())
        if nearest <= 1e-9:
            return np.zeros(2)
        speed = repulsion_speed(nearest, self.settings.repulsion_speed)
        step = speed * dt
        near = d <= nearest + 2.0 * step  # herders about as near as the nearest
        candidates = [(away[near] / d[near, None]).sum(axis=0), away[int(np.argmin(d))]]
        for u in candidates:
            norm = float(np.hypot(*u))
            if norm < 1e-9:
                continue
            v = u * (speed / norm)
            v = self._keep_clear(i, sheep, v, dt, herders=herders, nearest=nearest)
            if v.any():
                return v
        return np.zeros(2)

    def _keep_clear(
        self,
        i: int,
        sheep: np.ndarray,
        v: np.ndarray,
        dt: float,
        herders: np.ndarray | None,
        nearest: float = 0.0,
    ) -> np.ndarray:
        """
        v, or its slide along one axis, or zero.

        Whichever first keeps the sheep in free space, ``spacing`` from the others and (if
        ``herders`` is given) no nearer to its nearest herder.
        """
        y = sheep[i]
        others = np.delete(sheep, i, axis=0)
        for trial in (
            v,
            self._around_neighbours(y, others, v, dt),
            np.array([v[0], 0.0]),
            np.array([0.0, v[1]]),
        ):
            if not trial.any():
                continue
            nxt = y + trial * dt
            if not shapely.intersects_xy(self._free, nxt[0], nxt[1]):
                continue
            if len(others):
                before = np.hypot(*(others - y).T)
                after = np.hypot(*(others - nxt).T)
                if np.any((after < self.settings.spacing) & (after < before)):
                    continue
            if herders is not None and np.hypot(*(herders - nxt).T).min() < nearest - 1e-12:
                continue
            return trial
        return np.zeros(2)

    def _around_neighbours(
        self, y: np.ndarray, others: np.ndarray, v: np.ndarray, dt: float
    ) -> np.ndarray:
        """
        V without its components towards the sheep it would come too near.

        A sheep pressed against another slides around it instead of stopping.
        """
        if not len(others):
            return v
        towards = others - y
        distance = np.hypot(*towards.T)
        nxt = np.hypot(*(others - (y + v * dt)).T)
        out = v.copy()
        for k in np.flatnonzero((nxt < self.settings.spacing) & (distance > 1e-9)):
            u = towards[k] / distance[k]
            out -= max(float(out @ u), 0.0) * u
        return out
