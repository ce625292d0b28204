"""
Cage verification (paper section 7, Algorithm 3, Proposition 1).

Herders at x_1..x_n induce the potential p_d(d_c(x)); its superlevel set at level
p_d(R) is the union of discs of radius R about the herders, whose topology the alpha
complex A(R) carries (gudhi; its filtration values are squared radii). In the plane
the first homology classes of A(R) are its bounded holes: groups of Delaunay
triangles not yet in A(R), joined across edges not yet in A(R), that do not reach the
unbounded face. A sheep at y is caged when some hole of some A(R) with R < d_c(y)
holds it; the boundary of that hole is its caging chain g, a closed polygon of
herders, and every point of g is within omega(g) (half its longest segment) of a
herder, so the chain is a fence of potential p_d(omega(g)) > p_d(d_c(y)).

The *optimal* chain (Proposition 1) is the one of the smallest R. With dual-graph
edge weights equal to the filtration values of the Delaunay edges, the hole holding
y's triangle closes at R^2 = the bottleneck (widest-path) value from that triangle
to the unbounded face, so one maximum-spanning-forest pass (Kruskal, descending)
gives the optimal R for every triangle at once.

Two paths compute it: gudhi's alpha complex (gudhi_holes.py, the reference, any team
size) and a compiled kernel (compiled_cage.py) for up to 16 herders and 10 sheep, which
``verify_cage`` uses wherever it applies; ``verify_cage_reference`` always takes the
gudhi path (the independent judges use it). Both give the same verdicts, chains and
margins (tests compare them on 100,000 configurations).

Units: metres in, metres out; chain indices refer to the rows of ``herders``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from herding_planner.caging import compiled_cage as kernel
from herding_planner.caging.cage_reasons import (
    COLLINEAR_TEXT,
    NO_HERDERS_TEXT,
    ON_HERDER_TEXT,
    ON_HOLE_BOUNDARY_TEXT,
    ON_SEGMENT_TEXT,
    OUTSIDE_HULL_TEXT,
    too_close_text,
    too_few_text,
    uncaged,
)
from herding_planner.caging.gudhi_holes import hole_results
from herding_planner.caging.points import as_points
from herding_planner.caging.potential import DEFAULT_POTENTIAL, DistancePotential
import numpy as np
from numpy.typing import ArrayLike


class SheepCage(NamedTuple):
    """
    Verification result for one sheep.

    ``chain`` is the optimal caging chain (herder indices, counter-clockwise, starting
    at the smallest index). It is also given for a sheep that sits in a hole but too
    close to a herder to be caged (``caged`` False, margin <= 0), since that chain is
    the fence the sheep would break.
    """

    caged: bool
    chain: tuple[int, ...]
    chain_width: float  # omega(g) [m]; nan without a chain
    distance: float  # d(y): distance to the nearest herder [m]
    margin: float  # d(y) - omega(g) [m]; nan without a chain
    fence_potential: float  # p_d(omega(g)); nan without a chain
    potential: float  # p_d(d(y))
    reason: str = ''  # why not caged; empty when caged
    # The chain's longest segment as two herder indices: the fence is weakest at its
    # midpoint (where an escaping sheep heads). None without a chain.
    weakest_segment: tuple[int, int] | None = None


class CageReport:
    """
    Verification of a whole flock: the flock is caged only if every sheep is.

    ``sheep`` holds one :class:`SheepCage` per sheep, in the order given; ``p_max`` is the
    paper's P_max, the largest p_d(d(y)) over the sheep. From the compiled path the
    records are built when first read: the planner's callers mostly ask only
    ``all_caged`` and ``min_margin``, which come from the kernel's rows directly.
    """

    __slots__ = ('_sheep', '_p_max', '_rows', '_potential')
    _sheep: tuple[SheepCage, ...] | None  # None until built from _rows
    _p_max: float
    _rows: np.ndarray
    _potential: DistancePotential

    def __init__(self, sheep: tuple[SheepCage, ...], p_max: float):
        self._sheep = tuple(sheep)
        self._p_max = float(p_max)
        self._rows = _NO_ROWS
        self._potential = DEFAULT_POTENTIAL

    @classmethod
    def _of_rows(cls, rows: np.ndarray, potential: DistancePotential) -> CageReport:
        """Report on the compiled kernel's rows (see compiled_cage.verify_packed), lazily."""
        report = cls.__new__(cls)
        report._sheep = None
        report._p_max = math.nan
        report._rows = rows
        report._potential = potential
        return report

    @property
    def sheep(self) -> tuple[SheepCage, ...]:
        sheep = self._sheep
        if sheep is None:
            sheep, self._p_max = _compiled_results(self._rows, self._potential)
            self._sheep = sheep
        return sheep

    @property
    def p_max(self) -> float:
        """P_max: max over sheep of p_d(d(y)); nan without sheep."""
        if self._sheep is None:
            self.sheep  # noqa: B018 (builds the records and P_max)
        return self._p_max

    @property
    def all_caged(self) -> bool:
        if self._sheep is None:
            rows = self._rows.tolist()
            return bool(rows) and all(row[kernel.CODE] == kernel.CAGED for row in rows)
        return bool(self._sheep) and all(s.caged for s in self._sheep)

    @property
    def min_margin(self) -> float:
        """Smallest margin over all sheep [m]; -inf if any sheep has no chain at all."""
        if self._sheep is None:
            margins = [
                row[kernel.DISTANCE] - row[kernel.WIDTH] if row[kernel.CHAIN_LEN] else -math.inf
                for row in self._rows.tolist()
            ]
        else:
            margins = [s.margin if s.chain else -math.inf for s in self._sheep]
        return min(margins) if margins else math.nan

    def with_sheep(self, sheep: tuple[SheepCage, ...]) -> CageReport:
        """Return the same report with other per-sheep records (P_max kept)."""
        return CageReport(sheep, self.p_max)

    def __eq__(self, other) -> bool:
        if not isinstance(other, CageReport):
            return NotImplemented
        return (
            len(self.sheep) == len(other.sheep)
            and all(map(_same_record, self.sheep, other.sheep))
            and _same_value(self.p_max, other.p_max)
        )

    def __repr__(self) -> str:
        return f'CageReport(sheep={self.sheep!r}, p_max={self.p_max!r})'

    def __reduce__(self):
        return CageReport, (self.sheep, self.p_max)


def _same_value(a, b) -> bool:
    # nan equals nan here: a sheep without a chain has nan widths in both reports.
    return a == b or (isinstance(a, float) and isinstance(b, float) and a != a and b != b)


def _same_record(a: SheepCage, b: SheepCage) -> bool:
    return all(map(_same_value, a, b))


def verify_cage(
    herders: ArrayLike, sheep: ArrayLike, potential: DistancePotential = DEFAULT_POTENTIAL
) -> CageReport:
    """
    Which sheep the herders cage, and by which optimal chain (Algorithm 3).

    ``herders``: (n, 2) positions [m]; ``sheep``: (m, 2) positions [m]. Coincident
    herders count once (they induce the same potential); ``chain`` then names the
    first of them. Raises ValueError for NaN/inf or wrongly shaped input. Compiled for
    up to 16 herders and 10 sheep, through gudhi above or where the kernel defers.
    """
    # The planner's arrays skip as_points (the kernel checks finiteness itself).
    herders = herders if _plain_points(herders) else _kernel_points(herders, 'herders')
    sheep = sheep if _plain_points(sheep) else _kernel_points(sheep, 'sheep')
    assert isinstance(herders, np.ndarray) and isinstance(sheep, np.ndarray)
    if 3 <= herders.shape[0] <= kernel.MAX_HERDERS and sheep.shape[0] <= kernel.MAX_SHEEP:
        try:
            status, rows = kernel.verify_packed(herders, sheep)
        except ZeroDivisionError:  # a degenerate case the kernel's checks missed: ask gudhi
            status = kernel.FAILED
        if status == kernel.CAGED:
            return CageReport._of_rows(rows, potential)
    return verify_cage_reference(herders, sheep, potential)


def cage_margin(herders: np.ndarray, sheep: np.ndarray) -> tuple[bool, float]:
    """
    (every sheep caged, smallest margin [m]).

    ``verify_cage``'s ``all_caged`` and ``min_margin`` without the result objects, for the
    planner's float (n, 2) arrays.
    """
    if 3 <= herders.shape[0] <= kernel.MAX_HERDERS and sheep.shape[0] <= kernel.MAX_SHEEP:
        try:
            caged, margin = kernel.min_cage_margin(
                np.ascontiguousarray(herders), np.ascontiguousarray(sheep)
            )
        except ZeroDivisionError:
            margin = -math.inf
        if margin != -math.inf:  # -inf: a case the kernel leaves to gudhi
            return bool(caged), float(margin)
    report = verify_cage_reference(herders, sheep)
    return report.all_caged, report.min_margin


def verify_cage_reference(
    herders: ArrayLike, sheep: ArrayLike, potential: DistancePotential = DEFAULT_POTENTIAL
) -> CageReport:
    """``verify_cage`` through gudhi's alpha complex only, for every team size."""
    herders = as_points(herders, 'herders')
    sheep = as_points(sheep, 'sheep')
    if len(herders) == 0:
        return _report([uncaged(math.inf, NO_HERDERS_TEXT) for _ in sheep], potential)
    unique_index = _distinct(herders.tolist())
    sheep_list = sheep.tolist()
    # sqrt(dx*dx + dy*dy), the kernel's formula, so both paths agree to the last bit.
    offsets = sheep[:, None, :] - herders[None, :, :]
    distances = np.sqrt(
        np.min(offsets[..., 0] * offsets[..., 0] + offsets[..., 1] * offsets[..., 1], axis=1)
        if len(sheep)
        else np.zeros(0)
    ).tolist()
    if len(unique_index) < 3:
        why = too_few_text(len(herders), len(unique_index))
        return _report([uncaged(d, why) for d in distances], potential)
    distinct = herders if len(unique_index) == len(herders) else herders[unique_index]
    results = hole_results(distinct, sheep_list, distances, unique_index)
    if results is None:
        return _report([uncaged(d, COLLINEAR_TEXT) for d in distances], potential)
    return _report(results, potential)


_FLOAT = np.dtype(np.float64)
_NO_ROWS = np.zeros((0, kernel.CHAIN))


def _plain_points(values) -> bool:
    # C order and writeable too: another array type would make numba compile the kernel
    # anew, for seconds.
    return (
        type(values) is np.ndarray
        and values.dtype == _FLOAT
        and values.ndim == 2
        and values.shape[1] == 2
        and values.flags.c_contiguous
        and values.flags.writeable
    )


def _kernel_points(values, name: str) -> np.ndarray:
    """Return a checked (k, 2) float array in C order that the kernels can write."""
    return np.array(as_points(values, name), dtype=float, order='C')


_TEXTS = {
    kernel.ON_HERDER: ON_HERDER_TEXT,
    kernel.OUTSIDE_HULL: OUTSIDE_HULL_TEXT,
    kernel.ON_HOLE_BOUNDARY: ON_HOLE_BOUNDARY_TEXT,
    kernel.ON_SEGMENT: ON_SEGMENT_TEXT,
}


def _compiled_results(
    rows: np.ndarray, potential: DistancePotential
) -> tuple[tuple[SheepCage, ...], float]:
    """Return the SheepCage records and P_max of the kernel's rows."""
    results = []
    for row in rows.tolist():
        code, d = int(row[kernel.CODE]), row[kernel.DISTANCE]
        length = int(row[kernel.CHAIN_LEN])
        if not length:
            results.append(uncaged(d, _TEXTS[code]))
            continue
        w = row[kernel.WIDTH]
        reason = (
            ''
            if code == kernel.CAGED
            else (too_close_text(d, w) if code == kernel.TOO_CLOSE else _TEXTS[code])
        )
        chain = tuple(map(int, row[kernel.CHAIN: kernel.CHAIN + length]))
        results.append(
            (
                code == kernel.CAGED,
                chain,
                w,
                d,
                d - w,
                reason,
                (int(row[kernel.WEAK_A]), int(row[kernel.WEAK_B])),
            )
        )
    return _records(results, potential)


def _report(results: list[tuple], potential: DistancePotential) -> CageReport:
    """Return the report of per-sheep result rows (see ``_records``)."""
    return CageReport(*_records(results, potential))


def _records(
    results: list[tuple], potential: DistancePotential
) -> tuple[tuple[SheepCage, ...], float]:
    """
    Build the SheepCage records with their potentials, evaluated in one vectorised call.

    ``results`` rows: (caged, chain, chain_width, distance, margin, reason, weakest_segment).
    Return the records and P_max (nan without sheep).
    """
    m = len(results)
    distances = [r[3] for r in results] + [r[2] for r in results]
    of_floats = getattr(potential, 'of_floats', None)
    values = (
        of_floats(distances)
        if of_floats is not None
        else np.asarray(potential(np.array(distances, dtype=float)), dtype=float).tolist()
    )
    # tuple.__new__: a NamedTuple's own constructor costs a Python call per sheep.
    sheep = tuple(
        [
            _new_tuple(
                SheepCage, (r[0], r[1], r[2], r[3], r[4], values[m + i], values[i], r[5], r[6])
            )
            for i, r in enumerate(results)
        ]
    )
    return sheep, (max(values[:m]) if m else math.nan)


_new_tuple = tuple.__new__


def _distinct(points: list) -> list[int]:
    """Return the indices of the first herder at each distinct position."""
    rows = list(map(tuple, points))
    if len(set(rows)) == len(rows):
        return list(range(len(rows)))
    first: dict[tuple, int] = {}
    return [first.setdefault(row, i) for i, row in enumerate(rows) if row not in first]


def is_caging(
    herders: ArrayLike, sheep: ArrayLike, potential: DistancePotential = DEFAULT_POTENTIAL
) -> bool:
    """Return True if the herders cage every sheep."""
    return verify_cage(herders, sheep, potential).all_caged
