"""
The search tree of the RRT caging planner, and the deadline of one planning attempt.

The tree is in flat numpy buffers for compiled nearest-node queries (compiled_tree.py).
"""

from __future__ import annotations

import time

from herding_planner.planning.compiled_tree import any_within, bucket_insert, nearest_filed
import numpy as np


class SearchTree:
    """
    Nodes in flat numpy buffers, for compiled nearest-node queries.

    ``extent`` (xmin, ymin, xmax, ymax) [m] and ``cell`` [m] lay out the buckets of
    node centroids (compiled_tree.any_within); centroids outside the extent share its
    border cells.
    """

    def __init__(
        self,
        n: int,
        m: int,
        extent: tuple[float, float, float, float] = (0.0, 0.0, 1.0, 1.0),
        cell: float = 0.05,
        capacity: int = 1024,
    ):
        self.n, self.m, self.size = n, m, 0
        self.configs = np.empty((capacity, n, 2))
        self.sheep = np.empty((capacity, m, 2))
        self.parent = np.empty(capacity, dtype=np.int64)
        self.margin = np.empty(capacity)
        self.progress = np.empty(capacity)
        self.following = np.full(capacity, -1, dtype=np.int64)
        xmin, ymin, xmax, ymax = extent
        cells_x, cells_y = int((xmax - xmin) / cell) + 1, int((ymax - ymin) / cell) + 1
        self.bucket_shape = np.array([xmin, ymin, cell, cells_x, cells_y], dtype=float)
        self.bucket_heads = np.full(cells_x * cells_y, -1, dtype=np.int64)

    def reserve(self, extra: int) -> None:
        """Room for ``extra`` more nodes (the compiled extension writes into the buffers)."""
        while self.size + extra > len(self.parent):
            grow = lambda a: np.concatenate([a, np.empty_like(a)])  # noqa: E731
            self.configs, self.sheep = grow(self.configs), grow(self.sheep)
            self.parent, self.margin, self.progress = (
                grow(self.parent),
                grow(self.margin),
                grow(self.progress),
            )
            self.following = grow(self.following)

    def add(self, config, sheep, parent: int, margin: float, progress: float) -> int:
        self.reserve(1)
        k = self.size
        self.configs[k], self.sheep[k] = config, sheep
        self.parent[k], self.margin[k], self.progress[k] = parent, margin, progress
        bucket_insert(self.bucket_heads, self.following, self.bucket_shape, self.configs, k)
        self.size += 1
        return k

    def any_within(self, config, radius: float) -> bool:
        """Return whether some node is within ``radius`` [m] of ``config`` (configurations)."""
        return bool(
            any_within(
                self.bucket_heads,
                self.following,
                self.bucket_shape,
                self.configs,
                np.ascontiguousarray(config, dtype=float),
                radius,
            )
        )

    def nearest(self, config) -> tuple[int, float]:
        """(index, configuration distance [m]) of the node nearest to ``config``."""
        k, distance = nearest_filed(
            self.bucket_heads,
            self.following,
            self.bucket_shape,
            self.configs,
            np.ascontiguousarray(config, dtype=float),
        )
        return int(k), float(distance)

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
        return (time.process_time() - self.cpu0 if self.clock == 'cpu' else wall) >= self.limit

    def spent(self) -> str:
        wall = time.perf_counter() - self.wall0
        if self.clock == 'cpu':
            return f'{time.process_time() - self.cpu0:.1f} s of CPU ({wall:.1f} s wall)'
        return f'{wall:.1f} s'
