"""
A motion-capture system as the robots' bridges see it: noisy, late, lossy (no ROS).

Every ``period`` it captures each subject's true pose and delivers it ``latency`` s
later, with Gaussian position noise, random dropout, and scheduled faults that real
VICON-style bridges show:

* ``origin``: an occluded subject reported at the origin with an identity orientation;
* ``nan``:    an occluded subject reported with NaN position and orientation;
* ``stop``:   the subject's stream stops (nothing is delivered);
* ``jump``:   the subject is reported ``JUMP_OFFSET`` (1 m) away along +x, as when the
              system mistakes another marker set for it.

A fault is written ``subject:kind:start:end`` (times in simulated seconds).
Positions in metres; quaternions in ROS (x, y, z, w) order, z up.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
import math

import numpy as np

FAULT_KINDS = ('origin', 'nan', 'stop', 'jump')
JUMP_OFFSET = 1.0  # [m] along world x


@dataclass(frozen=True)
class MocapFault:
    subject: str
    kind: str
    start: float
    end: float

    @classmethod
    def parse(cls, text: str) -> 'MocapFault':
        parts = text.split(':')
        if len(parts) != 4:
            raise ValueError(f'mocap fault {text!r}: expected subject:kind:start:end')
        subject, kind, start, end = parts
        if kind not in FAULT_KINDS:
            raise ValueError(f'mocap fault {text!r}: kind must be one of {FAULT_KINDS}')
        try:
            start_t, end_t = float(start), float(end)
        except ValueError:
            raise ValueError(f'mocap fault {text!r}: start and end must be numbers [s]') from None
        if not end_t > start_t:
            raise ValueError(f'mocap fault {text!r}: end must be after start')
        return cls(subject, kind, start_t, end_t)

    def active(self, t: float) -> bool:
        return self.start <= t < self.end


@dataclass(frozen=True)
class MocapSample:
    subject: str
    stamp: float  # capture time [s]
    position: tuple[float, float, float]  # [m]
    orientation: tuple[float, float, float, float]  # x, y, z, w


class MocapModel:
    def __init__(
        self,
        noise: float = 0.0,
        latency: float = 0.0,
        dropout: float = 0.0,
        faults: tuple[MocapFault, ...] = (),
        seed: int = 0,
    ):
        if not (noise >= 0 and latency >= 0 and 0 <= dropout < 1):
            raise ValueError('noise and latency must be >= 0 and dropout in [0, 1)')
        self.noise, self.latency, self.dropout = noise, latency, dropout
        self.faults = tuple(faults)
        self._rng = np.random.default_rng(seed)
        self._in_flight: deque[tuple[float, MocapSample]] = deque()

    def capture(self, t: float, truth: dict[str, tuple[float, float, float]]) -> None:
        """Capture every subject's true (x, y, yaw) at time t."""
        for name, (x, y, yaw) in truth.items():
            fault = next((f.kind for f in self.faults if f.subject == name and f.active(t)), None)
            if fault == 'stop' or (self.dropout and self._rng.random() < self.dropout):
                continue
            if fault == 'origin':
                sample = MocapSample(name, t, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
            elif fault == 'nan':
                sample = MocapSample(name, t, (math.nan,) * 3, (math.nan,) * 4)
            else:
                if fault == 'jump':
                    x += JUMP_OFFSET
                if self.noise:
                    x, y = x + self._rng.normal(0, self.noise), y + self._rng.normal(0, self.noise)
                sample = MocapSample(
                    name, t, (x, y, 0.0), (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))
                )
            self._in_flight.append((t + self.latency, sample))

    def deliver(self, t: float) -> list[MocapSample]:
        """Return the samples whose latency has passed by time t, oldest first."""
        out = []
        while self._in_flight and self._in_flight[0][0] <= t + 1e-12:
            out.append(self._in_flight.popleft()[1])
        return out
