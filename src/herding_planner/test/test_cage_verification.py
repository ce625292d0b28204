"""Cage verification against an independent raster oracle, symmetries and hand-worked cases."""

import math
import pickle

from herding_planner.caging import compiled_cage
from herding_planner.caging.cage_comparison import differences
from herding_planner.caging.cage_verification import (
    CageReport,
    is_caging,
    verify_cage,
    verify_cage_reference,
)
from herding_planner.caging.potential import ExponentialPotential, InverseDistancePotential
from hypothesis import event, given, HealthCheck, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from scipy import ndimage

# --------------------------------------------------------------------------- the oracle

PIXELS = 360


class RasterOracle:
    """
    Decide whether a point can escape to infinity without entering a herder's disc.

    The discs have radius r about each herder.

    Independent of the verifier: no triangulation, no homology, just the union of
    discs rasterised on a grid and a 4-connected flood fill from the sheep. The grid
    reaches past every disc, so a fill that touches the grid's border has escaped.
    """

    def __init__(self, herders: np.ndarray, max_radius: float):
        pad = max_radius + 0.05 * (np.ptp(herders, axis=0).max() + max_radius) + 1e-3
        self.lo = herders.min(axis=0) - pad
        hi = herders.max(axis=0) + pad
        self.h = float((hi - self.lo).max()) / PIXELS
        xs = self.lo[0] + (np.arange(PIXELS) + 0.5) * self.h
        ys = self.lo[1] + (np.arange(PIXELS) + 0.5) * self.h
        dx2 = (xs[:, None] - herders[None, :, 0]) ** 2  # (P, n)
        dy2 = (ys[:, None] - herders[None, :, 1]) ** 2
        # A running minimum over the herders: numpy reduces a short last axis slowly.
        self.distance2 = dx2[:, None, 0] + dy2[None, :, 0]
        for k in range(1, len(herders)):
            np.minimum(self.distance2, dx2[:, None, k] + dy2[None, :, k], out=self.distance2)

    def escapes(self, y: np.ndarray, radius: float) -> bool:
        i, j = np.floor((np.asarray(y) - self.lo) / self.h).astype(int)
        if not (0 <= i < PIXELS and 0 <= j < PIXELS):
            return True
        free = self.distance2 > radius * radius
        assert free[i, j], 'the oracle must start from a free pixel'
        labels, _ = ndimage.label(free)  # default structure: 4-connectivity
        mine = labels[i, j]
        border = np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]])
        return bool(np.any(border == mine))


# --------------------------------------------------------------------------- configurations


@st.composite
def configurations(draw):
    """
    Herders (n, 2) and sheep (m, 2): a noisy ring around the sheep, or anywhere.

    Positions come from a numpy generator seeded by hypothesis: hypothesis's own float
    draws crowd at simple values (0, the bounds), which makes degenerate layouts
    common and genuine cages rare.
    """
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n = draw(st.integers(3, 8))
    m = draw(st.integers(1, 3))
    if draw(st.booleans()):
        ring = rng.uniform(2.0, 4.0)
        angles = (np.arange(n) + rng.uniform(-0.35, 0.35, n)) * 2 * np.pi / n
        radii = ring * rng.uniform(0.8, 1.2, n)
        herders = np.c_[radii * np.cos(angles), radii * np.sin(angles)]
        sheep_r, sheep_a = rng.uniform(0.0, 0.7 * ring, m), rng.uniform(0, 2 * np.pi, m)
        sheep = np.c_[sheep_r * np.cos(sheep_a), sheep_r * np.sin(sheep_a)]
    else:
        herders = rng.uniform(-4.0, 4.0, (n, 2))
        sheep = rng.uniform(-3.0, 3.0, (m, 2))
    return herders, sheep


@settings(
    max_examples=2000,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(configurations())
def test_verifier_agrees_with_the_raster_oracle(config):
    herders, sheep = config
    report = verify_cage(herders, sheep)
    # The compiled path is checked against the raster, gudhi's path against it.
    assert not differences(report, verify_cage_reference(herders, sheep))
    oracle = RasterOracle(herders, max_radius=float(np.max([s.distance for s in report.sheep])))
    tol = 3.0 * oracle.h
    for y, s in zip(sheep, report.sheep):
        if s.distance <= 3 * tol:
            continue  # too close to a herder for the raster to say anything
        event('caged' if s.caged else 'not caged')
        if s.caged:
            assert s.margin > 0 and s.chain
            if s.margin > 3 * tol:
                # A fence of potential just below the chain's holds the sheep...
                assert not oracle.escapes(y, s.chain_width + tol), s
            if s.chain_width > tol:
                # ...and nothing tighter does: the chain is optimal (Proposition 1).
                assert oracle.escapes(y, s.chain_width - tol), s
        else:
            # No fence of any potential above the sheep's own holds it.
            assert oracle.escapes(y, s.distance - tol), s


def _rotation(theta):
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


@settings(max_examples=600, deadline=None, derandomize=True, database=None)
@given(
    configurations(),
    st.floats(0, 2 * np.pi),
    st.floats(0.2, 5.0),
    st.tuples(st.floats(-100, 100), st.floats(-100, 100)),
)
def test_invariant_under_rotation_scaling_and_translation(config, theta, scale, shift):
    herders, sheep = config
    move = lambda p: scale * p @ _rotation(theta).T + np.array(shift)  # noqa: E731
    before = verify_cage(herders, sheep)
    after = verify_cage(move(herders), move(sheep))
    for a, b in zip(before.sheep, after.sheep):
        if not math.isnan(a.margin) and abs(a.margin) < 1e-6 * (1 + a.distance):
            continue  # on the caging threshold: rounding decides
        assert a.caged == b.caged, (a, b)
        assert b.distance == pytest.approx(scale * a.distance, rel=1e-6, abs=1e-9)
        if (
            a.caged
        ):  # (an uncaged sheep on the hull's rim may have a chain on one side of rounding only)
            assert b.chain == a.chain
            assert b.chain_width == pytest.approx(scale * a.chain_width, rel=1e-6)
            assert b.margin == pytest.approx(scale * a.margin, rel=1e-6, abs=1e-6 * scale)


# --------------------------------------------------------------------------- worked by hand


def regular_polygon(n, radius=2.0, centre=(0.0, 0.0), phase=0.3):
    angles = phase + 2 * np.pi * np.arange(n) / n
    return np.asarray(centre) + radius * np.c_[np.cos(angles), np.sin(angles)]


@pytest.mark.parametrize('n', range(3, 11))
def test_regular_polygon_around_its_centre(n):
    rho = 2.0
    herders = regular_polygon(n, rho, centre=(1.0, -2.0))
    s = verify_cage(herders, [[1.0, -2.0]]).sheep[0]
    width = rho * math.sin(math.pi / n)  # half a side
    assert s.caged and s.reason == ''
    assert s.chain == tuple(range(n))  # every herder, counter-clockwise
    assert s.chain_width == pytest.approx(width)
    assert s.distance == pytest.approx(rho)
    assert s.margin == pytest.approx(rho * (1 - math.sin(math.pi / n)))
    assert s.fence_potential == pytest.approx(0.1**width)
    assert s.potential == pytest.approx(0.1**rho)


def test_regular_polygon_sheep_near_a_vertex_or_outside():
    herders = regular_polygon(6, 2.0, phase=0.0)  # side 2, chain width 1
    report = verify_cage(herders, [[1.5, 0.0], [0.9, 0.0], [0.0, 1.9], [0.0, 2.5]])
    near_vertex, inside, near_edge, outside = report.sheep
    assert not near_vertex.caged and near_vertex.chain == tuple(range(6))
    assert near_vertex.margin == pytest.approx(0.5 - 1.0)
    assert 'close to a herder' in near_vertex.reason
    assert inside.caged and inside.margin == pytest.approx(1.1 - 1.0)
    assert not near_edge.caged  # 1.9 is beyond the apothem sqrt(3) = 1.73: outside the hull
    assert not outside.caged and 'convex hull' in outside.reason
    assert not report.all_caged
    assert report.p_max == pytest.approx(0.1**0.5)


def test_square_with_a_sheep_off_centre_uses_the_four_sides():
    herders = [[0, 0], [2, 0], [2, 2], [0, 2]]
    s = verify_cage(herders, [[1.2, 0.9]]).sheep[0]
    assert s.caged and s.chain == (0, 1, 2, 3) and s.chain_width == pytest.approx(1.0)
    assert s.weakest_segment is not None and set(s.weakest_segment) <= {0, 1, 2, 3}


def test_two_separate_cages_hold_two_sheep():
    left = regular_polygon(3, 1.0, centre=(0, 0))
    right = regular_polygon(3, 1.0, centre=(10, 0))
    report = verify_cage(np.vstack([left, right]), [[0, 0], [10, 0]])
    a, b = report.sheep
    assert a.caged and b.caged and report.all_caged
    assert set(a.chain) == {0, 1, 2} and set(b.chain) == {3, 4, 5}


def test_a_tighter_inner_cage_is_preferred_to_the_outer_ring():
    outer = regular_polygon(8, 5.0)
    inner = regular_polygon(3, 0.8, phase=0.1)
    s = verify_cage(np.vstack([outer, inner]), [[0.05, 0.0]]).sheep[0]
    assert s.caged and set(s.chain) == {8, 9, 10}
    assert s.chain_width == pytest.approx(0.8 * math.sin(math.pi / 3))


def test_sheep_may_share_a_chain():
    report = verify_cage(regular_polygon(5, 3.0), [[0.2, 0.1], [-0.3, 0.4]])
    assert report.all_caged and report.sheep[0].chain == report.sheep[1].chain


# --------------------------------------------------------------------------- degenerate input


@pytest.mark.parametrize('herders', [[], [[0, 0]], [[0, 0], [1, 1]]])
def test_fewer_than_three_herders_cage_nothing(herders):
    s = verify_cage(herders, [[0.5, 0.5]]).sheep[0]
    assert not s.caged and ('fewer than 3' in s.reason or 'no herders' in s.reason)


def test_collinear_herders_cage_nothing():
    s = verify_cage([[0, 0], [1, 1], [2, 2], [3, 3]], [[1, 2]]).sheep[0]
    assert not s.caged and 'collinear' in s.reason


def test_coincident_herders_count_once():
    triangle = regular_polygon(3, 2.0)
    with_twin = np.vstack([triangle, triangle[1:2]])
    s = verify_cage(with_twin, [[0, 0]]).sheep[0]
    assert s.caged and s.chain == (0, 1, 2)
    s = verify_cage([[0, 0], [0, 0], [0, 0], [1, 0]], [[0.5, 0.5]]).sheep[0]
    assert not s.caged and 'coincide' in s.reason


def test_sheep_on_a_herder_or_on_a_chain_edge():
    herders = [[0, 0], [2, 0], [2, 2], [0, 2]]
    on_herder, on_edge = verify_cage(herders, [[2, 2], [1, 0]]).sheep
    assert not on_herder.caged and 'on a herder' in on_herder.reason
    assert not on_edge.caged and on_edge.chain and on_edge.margin <= 0
    assert 'segment' in on_edge.reason or 'close to a herder' in on_edge.reason


@pytest.mark.parametrize(
    'herders, sheep, problem',
    [
        ([[0, 0], [1, 0], [np.nan, 1]], [[0.3, 0.3]], 'herders: rows [2]'),
        ([[0, 0], [1, 0], [0, 1]], [[np.inf, 0.3]], 'sheep: rows [0]'),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0.3, 0.3]], 'herders: expected shape'),
        ([[0, 0], [1, 0], [0, 1]], [0.3, 0.3], 'sheep: expected shape'),
        ([['a', 'b']], [[0.3, 0.3]], 'herders: not an array of numbers'),
    ],
)
def test_bad_arrays_raise_value_errors_naming_the_problem(herders, sheep, problem):
    with pytest.raises(ValueError, match=problem.replace('[', r'\[').replace(']', r'\]')):
        verify_cage(herders, sheep)


def test_no_sheep_is_not_a_caged_flock():
    report = verify_cage(regular_polygon(4), np.zeros((0, 2)))
    assert report.sheep == () and not report.all_caged


@pytest.mark.parametrize('seed', range(20))
def test_a_report_reads_the_same_before_and_after_its_records_are_built(seed):
    # The compiled path answers all_caged and min_margin from the kernel's rows and builds
    # the per-sheep records only when asked: both ways must say the same.
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(3, 9)), int(rng.integers(1, 4))
    herders = regular_polygon(n, 2.0) + rng.normal(0.0, 0.3, (n, 2))
    sheep = rng.normal(0.0, 0.8, (m, 2))
    lazy = verify_cage(herders, sheep)
    all_caged, min_margin = lazy.all_caged, lazy.min_margin
    built = CageReport(lazy.sheep, lazy.p_max)
    assert (all_caged, min_margin) == (built.all_caged, built.min_margin)
    assert lazy == built == pickle.loads(pickle.dumps(lazy))
    assert not differences(lazy, verify_cage_reference(herders, sheep))


def test_read_only_or_strided_points_use_the_kernel_already_compiled():
    # Any other array type than a writeable float (k, 2) array in C order would make numba
    # compile the kernel anew, for seconds, inside the caller's planning time.
    herders, sheep = regular_polygon(6, 2.0), np.array([[0.1, 0.2]])
    expected = verify_cage(herders, sheep)
    compiled = len(compiled_cage.verify_packed.signatures)
    read_only = herders.copy()
    read_only.flags.writeable = False
    strided = np.asfortranarray(herders)
    for points in (read_only, strided, herders.tolist()):
        assert verify_cage(points, sheep) == expected
    assert len(compiled_cage.verify_packed.signatures) == compiled


# --------------------------------------------------------------------------- potentials


def test_caging_does_not_depend_on_the_choice_of_potential():
    herders = regular_polygon(5, 2.0)
    sheep = [[0.1, 0.2], [1.9, 0.1]]
    exp = verify_cage(herders, sheep, ExponentialPotential(0.1))
    inv = verify_cage(herders, sheep, InverseDistancePotential(0.1))
    assert [s.caged for s in exp.sheep] == [s.caged for s in inv.sheep]
    assert inv.sheep[0].fence_potential == pytest.approx(1 / (inv.sheep[0].chain_width + 0.1))
    assert inv.sheep[0].fence_potential > inv.sheep[0].potential
    assert is_caging(herders, sheep[:1]) and not is_caging(herders, sheep)


def test_p_max_is_the_largest_potential_any_sheep_feels():
    herders = regular_polygon(4, 2.0, phase=0.0)
    report = verify_cage(herders, [[0, 0], [1.5, 0]])
    assert report.p_max == pytest.approx(0.1**0.5)


@pytest.mark.parametrize('n', range(4, 11))
def test_sheep_on_interior_delaunay_edges_are_located(n):
    # Rays from the centre to the vertices of a regular polygon run along Delaunay
    # diagonals, where rounding can put a point outside both neighbouring triangles.
    herders = regular_polygon(n, 1.5707, centre=(4.0, 2.5), phase=0.77)
    sheep = (4.0, 2.5)
    points = np.array(sheep) + 0.2 * (herders - np.array(sheep))  # d = 0.8 R > omega
    report = verify_cage(herders, points)
    assert report.all_caged, [s.reason for s in report.sheep]


def test_a_point_rounding_puts_outside_both_triangles_of_a_diagonal_is_located():
    # Found by cage acquisition: a regular octagon and a point on the ray to vertex 7,
    # which is the Delaunay diagonal (3, 7).
    octagon = [
        [5.685561240837415, 2.492631096489447],
        [5.198477755146374, 3.591473833080087],
        [4.077058568909434, 4.024052947844797],
        [2.978215832318795, 3.5369694621537566],
        [2.5456367175540846, 2.4155502759168166],
        [3.0327202032451246, 1.3167075393261765],
        [4.154139389482064, 0.8841284245614665],
        [5.2529821260727045, 1.3712119102525062],
    ]
    s = verify_cage(octagon, [[4.745105960304251, 1.8547502167870737]]).sheep[0]
    assert s.caged, s.reason
