"""With equal radii the diagram is the ordinary spherical Voronoi diagram: regions and areas
must agree with ``scipy.spatial.SphericalVoronoi`` on the kinds of input scipy's own tests use
(random points, one hemisphere, a shifted and scaled sphere, Platonic solids, near-duplicates
scipy still accepts)."""

import numpy as np
import pytest
from conftest import (
    distinct_rows,
    polyhedron,
    same_vertex_set,
    sphere_sample,
    turns_counter_clockwise,
)
from scipy.spatial import SphericalVoronoi

from spherical_laguerre import SphericalLaguerreVoronoi

# Vertex coordinates of both are rounded circumcentres; coordinates closer than this are the
# same vertex (scipy repeats a vertex of degree > 3 once per triangle around it).
VERTEX_TOL = 1e-9
AREA_TOL = 1e-10


def assert_matches_scipy(points, radius=1.0, center=None, method="clip"):
    ours = SphericalLaguerreVoronoi(points, radius=radius, center=center, method=method)
    theirs = SphericalVoronoi(points, radius=radius, center=center)
    theirs.sort_vertices_of_regions()
    assert len(ours.regions) == len(theirs.regions) == len(points)
    c = np.zeros(3) if center is None else np.asarray(center, dtype=float)
    for i, (a, b) in enumerate(zip(ours.regions, theirs.regions)):
        assert len(set(a)) == len(a), f"region {i} repeats a vertex"
        va = ours.vertices[a]
        vb = theirs.vertices[b]
        # Degenerate input (Platonic solids): once rounded, its vertices of degree > 3 are
        # exactly split into several vertices with edges of length ~1e-16, and scipy repeats
        # them once per triangle; both are compared as sets of positions.
        va = va[distinct_rows(va, VERTEX_TOL * radius)]
        vb = vb[distinct_rows(vb, VERTEX_TOL * radius)]
        assert same_vertex_set(va, vb, VERTEX_TOL * radius), f"region {i}"
        assert turns_counter_clockwise(ours.vertices - c, a), f"region {i} not CCW"
    np.testing.assert_allclose(
        ours.calculate_areas(), theirs.calculate_areas(), rtol=0, atol=AREA_TOL * radius**2
    )
    assert not ours.empty.any() and len(ours.duplicates) == 0
    return ours


@pytest.mark.parametrize("method", ["clip", "hull"])
@pytest.mark.parametrize("n,seed", [(4, 0), (10, 1), (50, 2), (500, 3), (3000, 4)])
def test_random_points(n, seed, method):
    assert_matches_scipy(sphere_sample(n, seed), method=method)


@pytest.mark.parametrize("n,seed", [(10, 5), (500, 6)])
@pytest.mark.parametrize("radius,shift", [(1.0, False), (0.5, True), (2.0, True)])
def test_one_hemisphere_scaled_and_shifted(n, seed, radius, shift):
    p = sphere_sample(n, seed)
    p[:, 0] = np.abs(p[:, 0])
    center = np.array([1.0, 2.0, 3.0]) if shift else None
    q = radius * p + (0.0 if center is None else center)
    ours = assert_matches_scipy(q, radius=radius, center=center)
    assert abs(ours.calculate_areas().sum() - 4 * np.pi * radius**2) < 1e-9 * radius**2


def test_scipy_fixed_points_and_vertex_count():
    p = np.array(
        [
            [-0.78928481, -0.16341094, 0.59188373],
            [-0.66839141, 0.73309634, 0.12578818],
            [0.32535778, -0.92476944, -0.19734181],
            [-0.90177102, -0.03785291, -0.43055335],
            [0.71781344, 0.68428936, 0.12842096],
            [-0.96064876, 0.23492353, -0.14820556],
            [0.73181537, -0.22025898, -0.6449281],
            [0.79979205, 0.54555747, 0.25039913],
        ]
    )
    # Given to 8 digits: off the unit sphere by ~1e-8, which scipy keeps and this package
    # normalises away, so both get the normalised points.
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    ours = assert_matches_scipy(p)
    assert len(ours.vertices) == 2 * len(p) - 4


@pytest.mark.parametrize(
    "name", ["tetrahedron", "octahedron", "cube", "icosahedron", "dodecahedron"]
)
def test_platonic_solids(name):
    p = polyhedron(name)
    ours = assert_matches_scipy(p)
    np.testing.assert_allclose(ours.calculate_areas(), 4 * np.pi / len(p), atol=1e-12)


@pytest.mark.parametrize("separation", [2e-6, 1e-5, 1e-4])
def test_near_duplicates_scipy_accepts(separation):
    """Pairs of generators a few times scipy's threshold (1e-6) apart."""
    base = sphere_sample(200, 7)
    rng = np.random.default_rng(8)
    offset = rng.standard_normal(base.shape)
    offset -= np.einsum("ij,ij->i", offset, base)[:, None] * base
    offset /= np.linalg.norm(offset, axis=1, keepdims=True)
    twins = base[:40] + separation * offset[:40]
    twins /= np.linalg.norm(twins, axis=1, keepdims=True)
    assert_matches_scipy(np.concatenate([base, twins]))
