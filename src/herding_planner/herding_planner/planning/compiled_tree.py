"""
Nearest-node queries of the RRT's search tree, compiled with numba.

Configurations are (n, 2) herder positions; their distance is the Euclidean norm over
all 2n coordinates. Two configurations within distance r have centroids within
r / sqrt(n) of each other (Cauchy-Schwarz), so a grid of buckets over the centroids
answers "is any node within epsilon?" (AddVertex's last test, asked for every
candidate node) from a few cells instead of the whole tree, and the nearest node
(Extend's start) from rings of cells about the query. Metres throughout.
"""

from __future__ import annotations

from herding_planner.jit import njit
import numpy as np

# Indices into a bucket grid's ``shape`` array: origin, cell size, cells per axis.
ORIGIN_X, ORIGIN_Y, CELL, CELLS_X, CELLS_Y = range(5)


@njit
def _centroid(config):
    cx, cy = 0.0, 0.0
    for i in range(config.shape[0]):
        cx += config[i, 0]
        cy += config[i, 1]
    return cx / config.shape[0], cy / config.shape[0]


@njit
def _cell_index(value, origin, cell, cells):
    return min(max(int(np.floor((value - origin) / cell)), 0), cells - 1)


@njit
def bucket_insert(heads, following, shape, configs, k):
    """File node k (configs[k]) in the bucket of its centroid."""
    cx, cy = _centroid(configs[k])
    i = _cell_index(cx, shape[ORIGIN_X], shape[CELL], int(shape[CELLS_X]))
    j = _cell_index(cy, shape[ORIGIN_Y], shape[CELL], int(shape[CELLS_Y]))
    b = i * int(shape[CELLS_Y]) + j
    following[k] = heads[b]
    heads[b] = k


@njit
def any_within(heads, following, shape, configs, config, radius):
    """Return whether some filed node is within ``radius`` of ``config`` (distance <= radius)."""
    cx, cy = _centroid(config)
    reach = radius / np.sqrt(config.shape[0])
    cells_x, cells_y = int(shape[CELLS_X]), int(shape[CELLS_Y])
    i0 = _cell_index(cx - reach, shape[ORIGIN_X], shape[CELL], cells_x)
    i1 = _cell_index(cx + reach, shape[ORIGIN_X], shape[CELL], cells_x)
    j0 = _cell_index(cy - reach, shape[ORIGIN_Y], shape[CELL], cells_y)
    j1 = _cell_index(cy + reach, shape[ORIGIN_Y], shape[CELL], cells_y)
    limit = radius * radius
    for i in range(i0, i1 + 1):
        for j in range(j0, j1 + 1):
            k = heads[i * cells_y + j]
            while k >= 0:
                total = 0.0
                for h in range(config.shape[0]):
                    dx, dy = configs[k, h, 0] - config[h, 0], configs[k, h, 1] - config[h, 1]
                    total += dx * dx + dy * dy
                if total <= limit:
                    return True
                k = following[k]
    return False


@njit
def _scan_cell(heads, following, configs, config, b, best, best_k):
    k = heads[b]
    while k >= 0:
        total = 0.0
        for h in range(config.shape[0]):
            dx, dy = configs[k, h, 0] - config[h, 0], configs[k, h, 1] - config[h, 1]
            total += dx * dx + dy * dy
            if total >= best:
                break
        if total < best:
            best, best_k = total, k
        k = following[k]
    return best, best_k


@njit
def nearest_filed(heads, following, shape, configs, config):
    """
    (index, distance) of the filed node nearest to ``config``, exactly.

    The buckets in rings of cells about the query's centroid until no nearer node can lie
    farther out (a node whose centroid is d away is at least sqrt(n) d away). Every filed
    node's centroid must lie inside the buckets' extent (tree nodes do).
    """
    n = config.shape[0]
    cx, cy = _centroid(config)
    cell = shape[CELL]
    cells_x, cells_y = int(shape[CELLS_X]), int(shape[CELLS_Y])
    qi = int(np.floor((cx - shape[ORIGIN_X]) / cell))
    qj = int(np.floor((cy - shape[ORIGIN_Y]) / cell))
    reach = max(abs(qi), abs(qi - cells_x + 1), abs(qj), abs(qj - cells_y + 1))
    best, best_k = np.inf, -1
    for r in range(reach + 1):
        if r >= 1 and n * ((r - 1) * cell) ** 2 >= best:
            break
        for i in range(max(qi - r, 0), min(qi + r, cells_x - 1) + 1):
            if i == qi - r or i == qi + r:  # a full column of the ring
                for j in range(max(qj - r, 0), min(qj + r, cells_y - 1) + 1):
                    best, best_k = _scan_cell(
                        heads, following, configs, config, i * cells_y + j, best, best_k
                    )
            else:  # its top and bottom cells
                for j in (qj - r, qj + r):
                    if 0 <= j < cells_y:
                        best, best_k = _scan_cell(
                            heads, following, configs, config, i * cells_y + j, best, best_k
                        )
    return best_k, np.sqrt(best)


@njit
def nearest_by_herder_distances(configs, size, config):
    """
    Index of the node among ``configs[:size]`` nearest by the sum of per-herder distances.

    A linear scan (the authors' configuration space, one plane per herder: baseline (b) of
    authors_code_baseline.py); the first of equally near nodes.
    """
    best, best_k = np.inf, -1
    for k in range(size):
        total = 0.0
        for i in range(config.shape[0]):
            dx, dy = configs[k, i, 0] - config[i, 0], configs[k, i, 1] - config[i, 1]
            total += np.sqrt(dx * dx + dy * dy)
        if total < best:
            best, best_k = total, k
    return best_k


KERNELS = (bucket_insert, any_within, nearest_filed, nearest_by_herder_distances)


def warm_up() -> None:
    """Compile (or load from numba's cache) this module's kernels."""
    configs = np.zeros((4, 3, 2))
    heads, following = np.full(4, -1, np.int64), np.full(4, -1, np.int64)
    shape = np.array([0.0, 0.0, 1.0, 2.0, 2.0])
    bucket_insert(heads, following, shape, configs, 0)
    any_within(heads, following, shape, configs, configs[1], 0.1)
    nearest_filed(heads, following, shape, configs, configs[0])
    nearest_by_herder_distances(configs, 4, configs[0])
