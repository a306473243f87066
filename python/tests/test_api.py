"""The scipy-compatible surface: attribute types and meanings, the sphere's radius and
centre, the compressed regions, the edges, the lon/lat helpers, and the GIL release."""

import threading
import time

import numpy as np
from conftest import sphere_sample

import spherical_laguerre as sl
from spherical_laguerre import SphericalLaguerreVoronoi


def weighted(n=300, seed=0):
    rng = np.random.default_rng(seed)
    return sphere_sample(n, seed), rng.uniform(0.0, 0.3, n)


def test_attribute_types_like_scipy():
    points, radii = weighted()
    sv = SphericalLaguerreVoronoi(memoryview(points), radii.tolist(), radius=1, center=(1, 2, 3))
    assert sv.points.dtype == np.float64 and sv.points.shape == (300, 3)
    assert sv.center.dtype == np.float64 and isinstance(sv.radius, float)
    assert sv.vertices.dtype == np.float64 and sv.vertices.shape[1] == 3
    assert isinstance(sv.regions, list) and all(isinstance(r, list) for r in sv.regions)
    assert all(type(v) is int for r in sv.regions for v in r)
    assert sv.calculate_areas().shape == (300,)
    for a in (
        sv.regions_indptr,
        sv.regions_indices,
        sv.ridge_points,
        sv.ridge_vertices,
        sv.duplicates,
    ):
        assert a.dtype == np.int64
    assert sv.empty.dtype == np.bool_
    before = [list(r) for r in sv.regions]
    assert sv.sort_vertices_of_regions() is None
    assert sv.regions == before
    assert len(sv) == 300 and "300 caps" in repr(sv)


def test_points_are_a_copy():
    points, radii = weighted(50)
    given = points.copy()
    sv = SphericalLaguerreVoronoi(given, radii)
    given[:] = 0.0
    np.testing.assert_array_equal(sv.points, points)


def test_scaling_and_translation():
    points, radii = weighted()
    unit = SphericalLaguerreVoronoi(points, radii)
    center = np.array([1.0, -2.0, 0.5])
    moved = SphericalLaguerreVoronoi(3.0 * points + center, radii, radius=3.0, center=center)
    assert moved.regions == unit.regions
    np.testing.assert_allclose(moved.vertices, 3.0 * unit.vertices + center, atol=1e-12)
    np.testing.assert_allclose(moved.calculate_areas(), 9.0 * unit.calculate_areas(), atol=1e-12)
    np.testing.assert_allclose(moved.union().area, 9.0 * unit.union().area, rtol=1e-13)
    q = sphere_sample(1000, 9)
    for a, b in zip(moved.locate(q + center), unit.locate(q)):
        np.testing.assert_array_equal(a, b)


def test_compressed_regions_equal_the_lists():
    points, radii = weighted()
    sv = SphericalLaguerreVoronoi(points, radii)
    ptr, idx = sv.regions_indptr, sv.regions_indices
    assert ptr[0] == 0 and ptr[-1] == len(idx) and len(ptr) == len(points) + 1
    assert [idx[ptr[i] : ptr[i + 1]].tolist() for i in range(len(points))] == sv.regions
    np.testing.assert_array_equal(np.diff(ptr) == 0, sv.empty)


def test_ridges_follow_the_regions():
    points, radii = weighted()
    sv = SphericalLaguerreVoronoi(points, radii)
    pairs = set()
    for (i, j), (a, b) in zip(sv.ridge_points.tolist(), sv.ridge_vertices.tolist()):
        assert i < j and not sv.empty[i] and not sv.empty[j]
        ri, rj = sv.regions[i], sv.regions[j]
        k = ri.index(a)
        assert ri[(k + 1) % len(ri)] == b, "counter-clockwise around ridge_points[:, 0]"
        k = rj.index(b)
        assert rj[(k + 1) % len(rj)] == a, "clockwise around ridge_points[:, 1]"
        pairs.add((i, j))
    # Every pair of consecutive region vertices is one ridge.
    assert sum(len(r) for r in sv.regions) == 2 * len(sv.ridge_points)
    assert len(pairs) == len(sv.ridge_points)
    assert sv.ridge_points.tolist() == sorted(sv.ridge_points.tolist())


def test_methods_agree():
    points, radii = weighted(500, 3)
    clip = SphericalLaguerreVoronoi(points, radii, method="clip")
    hull = SphericalLaguerreVoronoi(points, radii, method="hull")
    check = clip.check()
    assert check.agree and check.valid and check.differences == [] and check.violations == []
    assert hull.method == "hull" and hull.check().agree
    np.testing.assert_array_equal(clip.empty, hull.empty)
    np.testing.assert_array_equal(clip.ridge_points, hull.ridge_points)
    np.testing.assert_allclose(clip.calculate_areas(), hull.calculate_areas(), atol=1e-13)


def test_lonlat_constructor_and_helpers():
    lon = np.array([0.0, 90.0, 180.0, -90.0, 0.0, 0.0, 139.69])
    lat = np.array([0.0, 0.0, 0.0, 0.0, 90.0, -90.0, 35.69])
    km = np.array([500.0, 800.0, 300.0, 1000.0, 2000.0, 100.0, 900.0])
    sv = SphericalLaguerreVoronoi.from_lonlat(lon, lat, km)
    xyz = sl.lonlat_to_xyz(lon, lat)
    np.testing.assert_array_equal(
        xyz[:6], [[1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]]
    )
    np.testing.assert_allclose(sv.points, xyz * sl.EARTH_RADIUS_KM, rtol=1e-15)
    np.testing.assert_allclose(sv.radii, km / sl.EARTH_RADIUS_KM, rtol=1e-15)
    np.testing.assert_array_equal(sv.radii, sl.km_to_radians(km))
    assert sv.radius == sl.EARTH_RADIUS_KM
    earth = 4 * np.pi * sl.EARTH_RADIUS_KM**2
    np.testing.assert_allclose(sv.calculate_areas().sum(), earth, rtol=1e-12)
    # The same caps through xyz and radians: the same diagram.
    same = SphericalLaguerreVoronoi(xyz, km / sl.EARTH_RADIUS_KM)
    assert same.regions == sv.regions
    back_lon, back_lat = sl.xyz_to_lonlat(xyz)
    np.testing.assert_allclose(back_lat, lat, atol=1e-12)
    np.testing.assert_allclose(np.cos(np.radians(back_lon - lon)), 1.0, atol=1e-12)
    # A cap of 2000 km radius around the north pole: its union area is the cap's area.
    cap = SphericalLaguerreVoronoi.from_lonlat([0.0], [90.0], [2000.0])
    r = 2000.0 / sl.EARTH_RADIUS_KM
    np.testing.assert_allclose(
        cap.union().area, 2 * np.pi * (1 - np.cos(r)) * sl.EARTH_RADIUS_KM**2, rtol=1e-12
    )


def test_locate_one_point():
    sv = SphericalLaguerreVoronoi(np.eye(3), [0.1, 0.1, 0.1])
    assert sv.locate([1.0, 0.01, 0.0]) == (0, True)
    assert sv.locate([0.0, 0.0, 5.0]) == (2, True)
    assert sv.locate([-1.0, -1.0, -1.0])[1] is False


def test_construction_and_queries_release_the_gil():
    points = sphere_sample(300_000, 11)
    done = threading.Event()
    elapsed = {}

    def work():
        t = time.perf_counter()
        sv = SphericalLaguerreVoronoi(points)
        sv.locate(points)
        elapsed["work"] = time.perf_counter() - t
        done.set()

    worker = threading.Thread(target=work)
    worker.start()
    last, gap = time.perf_counter(), 0.0
    while not done.is_set():
        now = time.perf_counter()
        gap, last = max(gap, now - last), now
        time.sleep(0.001)
    worker.join()
    # Holding the GIL, the library call would stop this loop for its whole duration.
    assert gap < 0.5 * elapsed["work"], (gap, elapsed)
