"""
Shortest paths over the clearance grid, for the flock's guidance path, compiled with numba.

Dijkstra's algorithm over the usable cells of a grid, each joined to its 8 neighbours; moving
between neighbours a and b costs resolution * |(di, dj)| * (penalty[a] + penalty[b]) / 2, the
graph guidance.py describes. A binary heap with lazy deletion; the search ends early once every
goal cell is settled. Lengths in metres.
"""

from __future__ import annotations

from herding_planner.jit import njit
import numpy as np

_STEPS = ((1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (-1, -1), (1, -1), (-1, 1))


@njit
def _push(heap_cost, heap_cell, size, cost, cell):
    i = size
    heap_cost[i], heap_cell[i] = cost, cell
    while i > 0:
        parent = (i - 1) // 2
        if heap_cost[parent] <= heap_cost[i]:
            break
        heap_cost[parent], heap_cost[i] = heap_cost[i], heap_cost[parent]
        heap_cell[parent], heap_cell[i] = heap_cell[i], heap_cell[parent]
        i = parent
    return size + 1


@njit
def _pop(heap_cost, heap_cell, size):
    cost, cell = heap_cost[0], heap_cell[0]
    size -= 1
    heap_cost[0], heap_cell[0] = heap_cost[size], heap_cell[size]
    i = 0
    while True:
        left, smallest = 2 * i + 1, i
        if left < size and heap_cost[left] < heap_cost[smallest]:
            smallest = left
        if left + 1 < size and heap_cost[left + 1] < heap_cost[smallest]:
            smallest = left + 1
        if smallest == i:
            break
        heap_cost[smallest], heap_cost[i] = heap_cost[i], heap_cost[smallest]
        heap_cell[smallest], heap_cell[i] = heap_cell[i], heap_cell[smallest]
        i = smallest
    return cost, cell, size


@njit
def grid_dijkstra(usable, penalty, resolution, source_i, source_j, goal):
    """
    (cost (nx, ny), predecessor (nx, ny) as flat cell index, -1 at the source and unreached).

    ``usable``, ``goal``: (nx, ny) booleans; the search stops once every usable goal cell is
    settled. Unreached cells cost inf.
    """
    nx, ny = usable.shape
    cost = np.full((nx, ny), np.inf)
    predecessor = np.full((nx, ny), -1, np.int64)
    done = np.zeros((nx, ny), np.bool_)
    goals_left = 0
    for i in range(nx):
        for j in range(ny):
            if goal[i, j] and usable[i, j]:
                goals_left += 1
    capacity = 8 * nx * ny + 1
    heap_cost = np.empty(capacity)
    heap_cell = np.empty(capacity, np.int64)
    cost[source_i, source_j] = 0.0
    size = _push(heap_cost, heap_cell, 0, 0.0, source_i * ny + source_j)
    diagonal = np.sqrt(2.0)
    while size > 0:
        c, cell, size = _pop(heap_cost, heap_cell, size)
        i, j = cell // ny, cell % ny
        if done[i, j]:
            continue
        done[i, j] = True
        if goal[i, j]:
            goals_left -= 1
            if goals_left == 0:
                break
        for di, dj in _STEPS:
            a, b = i + di, j + dj
            if a < 0 or a >= nx or b < 0 or b >= ny or not usable[a, b] or done[a, b]:
                continue
            length = diagonal if di != 0 and dj != 0 else 1.0
            new = c + resolution * length * 0.5 * (penalty[i, j] + penalty[a, b])
            if new < cost[a, b]:
                cost[a, b] = new
                predecessor[a, b] = cell
                size = _push(heap_cost, heap_cell, size, new, a * ny + b)
    return cost, predecessor


KERNELS = (grid_dijkstra,)


def warm_up() -> None:
    """Compile (or load from numba's cache) this module's kernel."""
    usable = np.ones((4, 3), np.bool_)
    goal = np.zeros((4, 3), np.bool_)
    goal[3, 2] = True
    grid_dijkstra(usable, np.ones((4, 3)), 0.1, 0, 0, goal)
