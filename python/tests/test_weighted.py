"""Weighted diagrams against brute force: the owner of a direction is the cap with the
largest Laguerre proximity ``(u . c_i) / cos r_i``, computed here for every cap in numpy."""

import numpy as np
import pytest
from conftest import proximities, sphere_sample, turns_counter_clockwise

from spherical_laguerre import SphericalLaguerreVoronoi

# Brute force in float64 cannot decide near-ties; directions whose two best proximities
# are closer than this are left out of the comparison.
TIE_MARGIN = 1e-9


def weighted_input(n, seed, max_radius):
    rng = np.random.default_rng(seed)
    return sphere_sample(n, seed), rng.uniform(0.0, max_radius, n)


@pytest.mark.parametrize("method", ["clip", "hull"])
@pytest.mark.parametrize("n,seed,max_radius", [(5, 0, 1.0), (60, 1, 0.6), (800, 2, 0.2)])
def test_locate_matches_brute_force(n, seed, max_radius, method):
    points, radii = weighted_input(n, seed, max_radius)
    sv = SphericalLaguerreVoronoi(points, radii, method=method)
    q = sphere_sample(20000, seed + 100)
    prox = proximities(q, points, radii)
    top2 = np.sort(prox, axis=1)[:, -2:]
    clear = top2[:, 1] - top2[:, 0] > TIE_MARGIN
    clear_in = np.abs(top2[:, 1] - 1.0) > TIE_MARGIN
    cell, inside = sv.locate(q)
    assert clear.sum() > 0.99 * len(q)
    np.testing.assert_array_equal(cell[clear], prox.argmax(axis=1)[clear])
    np.testing.assert_array_equal(inside[clear_in], (top2[:, 1] >= 1.0)[clear_in])
    # Empty regions own no direction.
    assert not sv.empty[cell].any()


@pytest.mark.parametrize("n,seed,max_radius", [(40, 3, 0.8), (1000, 4, 0.15)])
def test_vertices_are_where_their_caps_tie_for_the_maximum(n, seed, max_radius):
    points, radii = weighted_input(n, seed, max_radius)
    sv = SphericalLaguerreVoronoi(points, radii)
    prox = proximities(sv.vertices, points, radii)
    best = prox.max(axis=1)
    for i, region in enumerate(sv.regions):
        if region:
            np.testing.assert_allclose(prox[region, i], best[region], rtol=0, atol=1e-9)
            assert turns_counter_clockwise(sv.vertices, region), f"region {i}"
    # The input is chosen so that some caps are hidden (empty regions are exercised).
    assert sv.empty.sum() > 0, "the input should hide some caps"


def test_areas_match_monte_carlo_ownership():
    points, radii = weighted_input(30, 5, 0.7)
    sv = SphericalLaguerreVoronoi(points, radii)
    m = 400_000
    owner = proximities(sphere_sample(m, 6), points, radii).argmax(axis=1)
    share = np.bincount(owner, minlength=len(points)) / m * 4 * np.pi
    areas = sv.calculate_areas()
    sigma = 4 * np.pi * np.sqrt(np.maximum(areas / (4 * np.pi), 1e-6) / m)
    assert np.all(np.abs(share - areas) < 6 * sigma)
    assert abs(areas.sum() - 4 * np.pi) < 1e-10


def test_union_area_and_components_by_brute_force():
    points, radii = weighted_input(25, 7, 0.5)
    sv = SphericalLaguerreVoronoi(points, radii)
    m = 400_000
    covered = (proximities(sphere_sample(m, 8), points, radii).max(axis=1) >= 1.0).mean()
    union = sv.union()
    assert abs(union.area - covered * 4 * np.pi) < 6 * 4 * np.pi * np.sqrt(0.25 / m)
    # Components: caps meet iff the angle between centres is at most the sum of radii.
    angle = np.arccos(np.clip(points @ points.T, -1, 1))
    meet = angle <= radii[:, None] + radii[None, :]
    labels = np.arange(len(points))
    for _ in range(len(points)):
        labels = np.array([labels[meet[i]].min() for i in range(len(points))])
    count, ours = sv.components()
    assert count == len(set(labels))
    for i in range(len(points)):
        for j in range(len(points)):
            assert (ours[i] == ours[j]) == (labels[i] == labels[j])


def test_union_of_two_apart_caps_is_two_full_circles():
    r = 0.3
    sv = SphericalLaguerreVoronoi([[1, 0, 0], [-1, 0, 0]], [r, r], radius=2.0)
    union = sv.union()
    assert union.full.all() and sorted(union.circle) == [0, 1]
    np.testing.assert_allclose(union.area, 2 * 2 * np.pi * (1 - np.cos(r)) * 4, rtol=1e-14)
    np.testing.assert_array_equal(union.loops_indptr, [0, 1, 2])
    assert np.isnan(union.start).all()
    # Two hemispheres: one edge without vertices.
    np.testing.assert_array_equal(sv.ridge_points, [[0, 1]])
    np.testing.assert_array_equal(sv.ridge_vertices, [[-1, -1]])
    assert sv.components()[0] == 2


def test_union_arcs_lie_on_their_circles_and_chain():
    points, radii = weighted_input(15, 9, 0.6)
    union = SphericalLaguerreVoronoi(points, radii).union()
    part = ~union.full
    c = points[union.circle[part]]
    for ends in (union.start[part], union.end[part]):
        np.testing.assert_allclose(
            np.einsum("ij,ij->i", ends, c), np.cos(radii[union.circle[part]]), atol=1e-12
        )
    for k in range(len(union.loops_indptr) - 1):
        lo, hi = union.loops_indptr[k], union.loops_indptr[k + 1]
        for a in range(lo, hi):
            b = lo + (a - lo + 1) % (hi - lo)
            if not union.full[a]:
                np.testing.assert_allclose(union.end[a], union.start[b], atol=1e-12)


def test_hidden_cap_and_duplicates():
    big = [0.0, 0.0, 1.0]
    # Cap 1 lies inside cap 0, and its dual point inside the octahedron of the others'.
    axes = [[1.0, 0, 0], [0, -1.0, 0], [0, 0, -1.0], [0, 1.0, 0], [-1.0, 0, 0]]
    points = np.array([big, [0.0, 0.01, 1.0], axes[0], big] + axes[1:])
    radii = np.array([0.5, 0.01, 0.2, 0.5, 0.2, 0.2, 0.2, 0.2])
    sv = SphericalLaguerreVoronoi(points, radii)
    np.testing.assert_array_equal(sv.duplicates, [[3, 0]])
    np.testing.assert_array_equal(sv.empty, [False, True, False, True, False, False, False, False])
    assert sv.regions[1] == [] and sv.regions[3] == []
    areas = sv.calculate_areas()
    assert areas[1] == 0.0 and areas[3] == 0.0
    assert sv.check().agree
    # Neither the hidden cap nor the duplicate ever owns a direction.
    cell, _ = sv.locate(points)
    np.testing.assert_array_equal(cell, [0, 0, 2, 0, 4, 5, 6, 7])


def test_inputs_scipy_rejects():
    """One point, two points, and points on one great circle (scipy needs rank 3)."""
    one = SphericalLaguerreVoronoi([[0.0, 0.0, 2.0]])
    assert one.regions == [[]] and not one.empty.any() and len(one.vertices) == 0
    np.testing.assert_allclose(one.calculate_areas(), [4 * np.pi], rtol=1e-15)
    two = SphericalLaguerreVoronoi([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])
    assert two.regions == [[], []] and not two.empty.any()
    np.testing.assert_allclose(two.calculate_areas(), [2 * np.pi, 2 * np.pi], rtol=1e-15)
    # On the equator the regions are lunes between the poles; a lune spanning the angle
    # w has area 2 w, and each region spans half the gaps to its two neighbours.
    degrees = np.array([0.0, 53.0, 90.0, 180.0, 270.0])
    lon = np.radians(degrees)
    ring = SphericalLaguerreVoronoi(np.c_[np.cos(lon), np.sin(lon), np.zeros(5)])
    gaps = np.radians(np.diff(np.r_[degrees, 360.0]))
    spans = (gaps + np.roll(gaps, 1)) / 2
    np.testing.assert_allclose(ring.calculate_areas(), 2 * spans, rtol=1e-13)
    np.testing.assert_allclose(np.abs(ring.vertices[:, 2]), 1.0, rtol=1e-15)
    assert all(len(r) == 2 for r in ring.regions)
