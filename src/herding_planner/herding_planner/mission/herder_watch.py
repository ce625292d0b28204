"""
When a herder has failed, or is back: the planner node's rules (no ROS).

Two signs of a failure, each with its own way back:

* its bridge has fallen silent while others still speak (the rules: bridge_watch.py);
  it is back when its bridge is heard again;
* the mocap has not seen it for ``lost_timeout`` s in a mission, while it sees some
  subject (if it sees none, the mocap itself is down: nobody fails, the cage holds);
  lost time counts from the mission's start at the earliest (a pose the planner has not
  had yet, discovery still going on, is no failure). It is back when it is seen again.

A herder failed for one reason comes back only by that reason's way back; a herder
declared failed by the operator (the service) does not come back by itself. Indices are
positions in ``names``; times are seconds (steady clock for bridges, node clock for poses).
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from herding_planner.mission.bridge_watch import BridgeWatch


@dataclass(frozen=True)
class MembershipChange:
    herder: int
    failed: bool  # True: out of the team; False: may rejoin
    reason: str


class HerderWatch:
    """Decide which herders have failed and which are back."""

    def __init__(self, names: list[str], bridges: BridgeWatch | None, lost_timeout: float):
        if not lost_timeout >= 0:
            raise ValueError(f'lost_timeout must be >= 0, got {lost_timeout}')
        self.names = list(names)
        self.bridges = bridges
        self.lost_timeout = lost_timeout
        self._silent: set[int] = set()  # failed because its bridge went silent
        self._lost: set[int] = set()  # failed because the mocap lost it

    def bridge_heard(self, name: str, now: float, failed: set[int]) -> MembershipChange | None:
        """Return a status from ``name``'s bridge at ``now`` (steady clock)."""
        self.bridges.heard(name, now)
        i = self.names.index(name)
        if i in failed and i in self._silent:
            self._silent.discard(i)
            return MembershipChange(i, False, f'the bridge of {name} is back')
        return None

    def silent_bridges(self, now: float, failed: set[int]) -> list[MembershipChange]:
        if self.bridges is None:
            return []
        changes = []
        for name, silence in self.bridges.check(now, {self.names[i] for i in failed}):
            i = self.names.index(name)
            self._silent.add(i)
            changes.append(
                MembershipChange(i, True, f'its bridge has been silent for {silence:.1f} s')
            )
        return changes

    def lost_herders(
        self,
        ages: dict[str, float],
        pose_timeout: float,
        mission_time: float,
        failed: set[int],
        active: bool,
    ) -> list[MembershipChange]:
        """``ages``: seconds since each subject's last kept pose (inf: never seen)."""
        if self.lost_timeout <= 0 or not ages or min(ages.values()) > pose_timeout:
            return []
        changes = []
        for i, name in enumerate(self.names):
            if i in failed:
                if i in self._lost and ages[name] <= pose_timeout:
                    self._lost.discard(i)
                    changes.append(MembershipChange(i, False, f'herder {name} is seen again'))
            elif active and min(ages[name], mission_time) > self.lost_timeout:
                why = (
                    f'never seen in {mission_time:.1f} s of mission'
                    if math.isinf(ages[name])
                    else f'no pose for {ages[name]:.1f} s'
                )
                self._lost.add(i)
                changes.append(MembershipChange(i, True, why))
        return changes
