"""
Why a sheep is not caged: the texts both verification paths give, and the row format.

A verification row is (caged, chain, chain_width, distance, margin, reason,
weakest_segment), the fields of cage_verification.SheepCage but its potentials.
"""

from __future__ import annotations

import math

ON_HERDER_TEXT = 'the sheep is on a herder'
OUTSIDE_HULL_TEXT = (
    "the sheep is outside the herders' convex hull, so no chain of herders surrounds it"
)
ON_HOLE_BOUNDARY_TEXT = "the sheep is on the boundary of a hole of the herders' complex"
ON_SEGMENT_TEXT = 'the sheep is on a segment of its caging chain'
COLLINEAR_TEXT = 'the herders are collinear, so they enclose no region'
NO_HERDERS_TEXT = 'there are no herders'


def too_close_text(distance: float, width: float) -> str:
    return (
        f"the sheep is as close to a herder (d = {distance:.3g} m) as the chain's weakest point "
        f"(width {width:.3g} m) or closer, so its potential is not below the fence's"
    )


def too_few_text(herders: int, distinct: int) -> str:
    if herders < 3:
        return f'fewer than 3 herders ({herders})'
    return f'fewer than 3 distinct herder positions ({distinct}; the rest coincide)'


def uncaged(distance: float, reason: str) -> tuple:
    """Return the row of a sheep that no chain holds."""
    return (False, (), math.nan, float(distance), math.nan, reason, None)
