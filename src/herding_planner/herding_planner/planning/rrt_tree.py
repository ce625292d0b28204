"""The search tree of the RRT caging planner, in flat numpy buffers for vectorised
nearest-neighbour queries, and the deadline of one planning attempt."""
from __future__ import annotations

import math
import time

import numpy as np


class SearchTree:
    """Nodes in flat numpy buffers, for vectorised nearest-neighbour queries."""

    def __init__(self, n: int, m: int, capacity: int = 1024):
        self.n, self.m, self.size = n, m, 0
        self.configs = np.empty((capacity, n, 2))
        self.sheep = np.empty((capacity, m, 2))
        self.parent = np.empty(capacity, dtype=np.int64)
        self.margin = np.empty(capacity)
        self.progress = np.empty(capacity)

    def add(self, config, sheep, parent: int, margin: float, progress: float) -> int:
        if self.size == len(self.parent):
            grow = lambda a: np.concatenate([a, np.empty_like(a)])  # noqa: E731
            self.configs, self.sheep = grow(self.configs), grow(self.sheep)
            self.parent, self.margin, self.progress = grow(self.parent), grow(self.margin), grow(self.progress)
        k = self.size
        self.configs[k], self.sheep[k] = config, sheep
        self.parent[k], self.margin[k], self.progress[k] = parent, margin, progress
        self.size += 1
        return k

    def nearest(self, config) -> tuple[int, float]:
        diff = self.configs[:self.size] - config
        d2 = np.einsum("kij,kij->k", diff, diff)
        k = int(np.argmin(d2))
        return k, float(math.sqrt(d2[k]))

    def branch(self, k: int) -> list[int]:
        chain = [k]
        while self.parent[chain[-1]] >= 0:
            chain.append(int(self.parent[chain[-1]]))
        return chain[::-1]


class Deadline:
    """Whether a planning attempt has used up its time (the planner's time_clock)."""

    def __init__(self, limit: float, clock: str, wall_cap: float | None):
        self.limit, self.clock, self.wall_cap = limit, clock, wall_cap
        self.wall0, self.cpu0 = time.perf_counter(), time.process_time()

    def __call__(self) -> bool:
        wall = time.perf_counter() - self.wall0
        if self.wall_cap is not None and wall >= self.wall_cap:
            return True
        return (time.process_time() - self.cpu0 if self.clock == "cpu" else wall) >= self.limit

    def spent(self) -> str:
        wall = time.perf_counter() - self.wall0
        if self.clock == "cpu":
            return f"{time.process_time() - self.cpu0:.1f} s of CPU ({wall:.1f} s wall)"
        return f"{wall:.1f} s"
