"""
Whether two cage verifications agree: the compiled path held against gudhi's.

Used by the tests that compare the two paths and by the verification benchmark.
"""

from __future__ import annotations

import math

from herding_planner.caging.cage_verification import CageReport


def close(a: float, b: float, tolerance: float = 1e-9) -> bool:
    """Equal within ``tolerance`` absolute plus ``tolerance`` relative (nan equals nan)."""
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return abs(a - b) <= tolerance + tolerance * max(abs(a), abs(b))


def differences(
    fast: CageReport,
    reference: CageReport,
    unique_triangulation: bool = True,
    tolerance: float = 1e-9,
) -> list[str]:
    """
    List what differs between two reports of the same herders and sheep (empty: they agree).

    Always compared: every sheep's verdict and distance. A caged sheep's margin and
    width must be equal within ``tolerance``; its chain must be the same where the
    Delaunay triangulation is unique, else any optimal chain of the same width will do.
    An uncaged sheep's chain and reason (the fence it would break, and why) are
    compared only where the triangulation is unique.
    """
    if len(fast.sheep) != len(reference.sheep):
        return [f'{len(fast.sheep)} sheep against {len(reference.sheep)}']
    found = []
    for i, (a, b) in enumerate(zip(fast.sheep, reference.sheep)):
        if a.caged != b.caged:
            found.append(f'sheep {i}: caged {a.caged} against {b.caged} ({a.reason or b.reason})')
            continue
        if unique_triangulation and a.reason.split(' (')[0] != b.reason.split(' (')[0]:
            found.append(f'sheep {i}: reason {a.reason!r} against {b.reason!r}')
        if not close(a.distance, b.distance, tolerance):
            found.append(f'sheep {i}: distance {a.distance} against {b.distance}')
        if a.caged or unique_triangulation:
            if unique_triangulation and a.chain != b.chain:
                found.append(f'sheep {i}: chain {a.chain} against {b.chain}')
            for field in ('margin', 'chain_width', 'fence_potential'):
                if not close(getattr(a, field), getattr(b, field), tolerance):
                    found.append(
                        f'sheep {i}: {field} {getattr(a, field)} against {getattr(b, field)}'
                    )
    if not close(fast.p_max, reference.p_max, tolerance):
        found.append(f'p_max {fast.p_max} against {reference.p_max}')
    return found
