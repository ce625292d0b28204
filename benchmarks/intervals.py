"""
Bootstrap intervals for the benchmarks' means.

Resample whole units (a start of the planner tables, a seed of a mission study), since samples of
one unit are not independent.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def bootstrap_interval(
    values: Sequence[float], draws: int = 2000, level: float = 0.95
) -> tuple[float, float]:
    """
    Return the ``level`` percentile interval of the mean of ``values`` (one per unit).

    The interval is over ``draws`` resamples with replacement; a single value is its own
    interval. Seeded: the same values give the same interval.
    """
    values = np.asarray(values, dtype=float)
    if len(values) < 2:
        mean = float(values.mean()) if len(values) else float('nan')
        return mean, mean
    means = values[np.random.default_rng(0).integers(0, len(values), (draws, len(values)))].mean(
        axis=1
    )
    tail = 100.0 * (1.0 - level) / 2.0
    return float(np.percentile(means, tail)), float(np.percentile(means, 100.0 - tail))
