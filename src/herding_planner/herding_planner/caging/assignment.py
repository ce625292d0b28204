"""
Bottleneck (min-max) assignment of herders to target vertices.

The paper's VertRobAssignment: give each polygon vertex its own herder so that the
latest arrival is as early as possible. A min-max assignment is found by a binary
search over the candidate thresholds, each tested for a perfect matching with
``scipy.optimize.linear_sum_assignment`` on the 0/1 "too slow" matrix; among the
min-max assignments the one of least total time is returned.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment


def _matches_within(cost: np.ndarray, threshold: float) -> bool:
    too_slow = (~(cost <= threshold)).astype(float)  # inf (forbidden) is never within
    rows, cols = linear_sum_assignment(too_slow)
    return too_slow[rows, cols].sum() == 0.0


def has_assignment_within(cost: np.ndarray, threshold: float) -> bool:
    """
    Return whether every column can get its own row with cost <= threshold.

    (cost: rows >= columns)
    """
    ok = cost <= threshold
    if not ok.any(axis=0).all():  # Hall's condition for single columns: a quick reject
        return False
    return _matches_within(cost, threshold)


def bottleneck_assignment(cost: np.ndarray) -> tuple[np.ndarray, np.ndarray, float] | None:
    """
    (rows, cols, max cost) of a min-max assignment of every column to a distinct row.

    ``cost`` is (n_rows, n_cols) with n_rows >= n_cols; inf marks a forbidden pair.
    Returns None when no assignment avoids the forbidden pairs.
    """
    cost = np.asarray(cost, dtype=float)
    if cost.ndim != 2 or cost.shape[0] < cost.shape[1]:
        raise ValueError(f'cost must be (rows, cols) with rows >= cols, got {cost.shape}')
    if cost.shape[1] == 0:
        return np.zeros(0, int), np.zeros(0, int), 0.0
    finite = np.unique(cost[np.isfinite(cost)])
    if finite.size == 0 or not has_assignment_within(cost, finite[-1]):
        return None
    # The optimum is at least the largest of the columns' cheapest entries.
    lo = int(np.searchsorted(finite, np.min(cost, axis=0).max()))
    hi = finite.size - 1
    while lo < hi:
        mid = (lo + hi) // 2
        if has_assignment_within(cost, finite[mid]):
            hi = mid
        else:
            lo = mid + 1
    threshold = finite[lo]
    # Least total cost among the min-max assignments.
    capped = np.where(
        cost <= threshold, cost, threshold * cost.size + 1.0 + finite[-1] * cost.size
    )
    rows, cols = linear_sum_assignment(capped)
    return rows, cols, float(cost[rows, cols].max())
