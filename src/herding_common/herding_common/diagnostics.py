"""
/diagnostics (diagnostic_msgs/DiagnosticArray) from our nodes.

A lab can then watch the system with the standard tools (rqt_robot_monitor, ``ros2 topic
echo /diagnostics``).

:class:`RateCounter` counts events (poses) per name between two reports; :func:`status`
builds one DiagnosticStatus. Published at 1 Hz on the steady clock.
"""

from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

PERIOD = 1.0  # [s] between reports (steady clock)
OK, WARN, ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR


class RateCounter:
    """
    Count events per second per name, over the time since the last ``rates`` call.

    The first time: since ``start``, the steady-clock time [s] it was made at.
    """

    def __init__(self, names, start: float):
        self._counts = dict.fromkeys(names, 0)
        self._since = start

    def count(self, name: str) -> None:
        self._counts[name] = self._counts.get(name, 0) + 1

    def rates(self, now: float) -> dict[str, float]:
        elapsed = now - self._since
        rates = {name: (n / elapsed if elapsed > 0 else 0.0) for name, n in self._counts.items()}
        self._counts = dict.fromkeys(self._counts, 0)
        self._since = now
        return rates


def status(
    name: str, hardware_id: str, level: bytes, message: str, values: dict
) -> DiagnosticStatus:
    return DiagnosticStatus(
        level=level,
        name=name,
        hardware_id=hardware_id,
        message=message,
        values=[KeyValue(key=str(k), value=_text(v)) for k, v in values.items()],
    )


def array(header_stamp, statuses) -> DiagnosticArray:
    msg = DiagnosticArray(status=list(statuses))
    msg.header.stamp = header_stamp
    return msg


def _text(value) -> str:
    if isinstance(value, float):
        return f'{value:.4g}'
    return str(value)
