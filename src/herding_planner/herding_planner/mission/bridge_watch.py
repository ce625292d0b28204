"""
Which herders' bridges have fallen silent.

The planner's view of a herder that died or lost its link (no ROS). Times are seconds on a steady
clock, never simulated time: a cut link or a dead Pi stops nothing on the workstation's clock.

A bridge is silent when its last status is older than ``timeout``. It counts as failed
only if

* some other bridge was heard within ``timeout / 2``: when every bridge is silent at
  once, the fault is more likely here (this process starved, or the workstation's own
  link is down), so nobody fails and the bridges stop by their own watchdogs;
* the silence has lasted ``confirm`` s more, and this check is not the first after a
  stall of this process (a gap between checks longer than ``timeout``): after a stall
  the queued status messages arrive after the check that first finds them missing.
  (Seen on a 2-core machine under load: five bridges "silent" at once, all heard again
  0.1 s later.)
"""

from __future__ import annotations


class BridgeWatch:
    """Track the last status of every herder's bridge on the steady clock."""

    def __init__(self, timeout: float, confirm: float = 0.5):
        if not (timeout > 0 and confirm >= 0):
            raise ValueError(
                f'bridge timeout must be > 0 and confirm >= 0, got {timeout}, {confirm}'
            )
        self.timeout = timeout
        self.confirm = confirm
        self.last_heard: dict[str, float] = {}  # herder -> time of its bridge's last status
        self._silent_since: dict[str, float] = {}
        self._reported: set[str] = set()  # failed, and not heard since
        self._last_check: float | None = None

    def heard(self, name: str, now: float) -> None:
        self.last_heard[name] = now
        self._silent_since.pop(name, None)
        self._reported.discard(name)

    def check(self, now: float, out_of_team=frozenset()) -> list[tuple[str, float]]:
        """
        Return the herders whose bridge has failed since the last check.

        Each once until it is heard again, none of ``out_of_team``, with how long each has been
        silent [s].
        """
        stalled = self._last_check is not None and now - self._last_check > self.timeout
        self._last_check = now
        if stalled:  # let the statuses queued meanwhile come in first
            return []
        if not self.last_heard or now - max(self.last_heard.values()) > 0.5 * self.timeout:
            self._silent_since.clear()
            return []
        failed = []
        for name, heard in self.last_heard.items():
            if name in out_of_team or name in self._reported or now - heard <= self.timeout:
                self._silent_since.pop(name, None)
                continue
            if now - self._silent_since.setdefault(name, now) >= self.confirm:
                del self._silent_since[name]
                self._reported.add(name)
                failed.append((name, now - heard))
        return failed
