"""
The team of a mission.

Which herders are failed, which failed ones still stand in the cage (a stopped robot is still a
robot the sheep shy away from) and which the cage has left behind (obstacles for the planner).
Indices are the herders' positions in the team; positions [m] in the world frame (no ROS).
"""

from __future__ import annotations

from herding_planner.planning.rrt_caging_planner import fixed_herders_released
import numpy as np


class TeamMembership:
    """Track the failed herders, and which of them still stand in the cage."""

    def __init__(self, n_herders: int, standing_tolerance: float):
        self.n = n_herders
        self.standing_tolerance = standing_tolerance
        self.failed: set[int] = set()
        self.standing: dict[
            int, np.ndarray
        ] = {}  # failed herders still in the cage -> where they stand
        self.left_behind: dict[
            int, np.ndarray
        ] = {}  # failed herders the cage no longer needs -> where

    @property
    def available(self) -> list[int]:
        """Get the indices of the herders not declared failed."""
        return [i for i in range(self.n) if i not in self.failed]

    def stands_at(self, measured, where) -> bool:
        """Return whether a failed herder is still seen where it stopped."""
        return bool(
            np.all(np.isfinite(measured))
            and np.hypot(*(measured - where)) <= self.standing_tolerance
        )

    def moved(self, herders) -> list[int]:
        """
        Forget failed herders no longer seen where they stopped.

        The standing ones among them (the cage counted on them). ``herders``: measured, NaN
        rows where missing.
        """
        herders = np.asarray(herders, dtype=float)
        for i, where in list(self.left_behind.items()):
            if not self.stands_at(herders[i], where):
                del self.left_behind[i]  # no longer known where it is: no obstacle for the planner
        gone = [i for i, where in self.standing.items() if not self.stands_at(herders[i], where)]
        for i in gone:
            del self.standing[i]
        return gone

    def members(self) -> list[int]:
        """
        Return the herders that make the cage.

        The available ones and the failed ones still standing.
        """
        return sorted(set(self.available) | set(self.standing))

    def fixed(self, members) -> np.ndarray:
        """Per member: a failed herder standing in the cage (it cannot move)."""
        return np.array([i in self.standing for i in members])

    def fail(self, herder: int, position=None) -> bool:
        """Out of the team; True if it was in it. ``position``: where it stands, if measured."""
        if not 0 <= herder < self.n:
            raise ValueError(f'no herder {herder} (the team has {self.n})')
        if herder in self.failed:
            return False
        self.failed.add(herder)
        if position is not None and np.all(np.isfinite(position)):
            self.standing[herder] = np.asarray(position, dtype=float).copy()
        return True

    def recover(self, herder: int) -> bool:
        """Back in the team (at the next acquisition); True if it was out."""
        if herder not in self.failed:
            return False
        self.failed.discard(herder)
        self.standing.pop(herder, None)
        self.left_behind.pop(herder, None)
        return True

    def release_standing(self, cage, sheep, members, min_margin: float) -> list[int]:
        """
        Let the standing failed herders leave the cage once the others cage the flock alone.

        They stay obstacles (rrt_caging_planner.fixed_herders_released). Returns which left.
        ``cage``: the members' measured positions.
        """
        fixed = self.fixed(members)
        if not fixed.any() or not fixed_herders_released(cage, sheep, fixed, min_margin):
            return []
        left = sorted(self.standing)
        for i in left:
            self.left_behind[i] = self.standing.pop(i)
        return left
