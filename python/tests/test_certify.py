"""The exact certificate from Python: ``verify`` accepts scipy's correct diagrams and this
package's own, rejects corrupted ones naming the problem, and refuses malformed input; the
centroids of symmetric inputs are their generators."""

import numpy as np
import pytest
from conftest import polyhedron, sphere_sample
from scipy.spatial import SphericalVoronoi

from spherical_laguerre import (
    CertificateError,
    SphericalLaguerreVoronoi,
    verify,
)


def scipy_diagram(points, **kwargs):
    sv = SphericalVoronoi(points, **kwargs)
    sv.sort_vertices_of_regions()
    return sv


@pytest.mark.parametrize("seed", [0, 1])
def test_scipy_random_points_are_certified(seed):
    points = sphere_sample(400, seed)
    sv = scipy_diagram(points)
    certificate = verify(points, None, sv.vertices, sv.regions)
    assert certificate.certified and certificate.violation_count == 0
    assert certificate.counts["caps"] == certificate.counts["cells"] == 400
    assert certificate.counts["vertices"] == len(sv.vertices) == 2 * 400 - 4
    assert certificate.counts["coordinates"] == len(sv.vertices)


def test_scipy_on_a_shifted_scaled_sphere_is_certified():
    center = np.array([1.0, -2.0, 0.5])
    points = sphere_sample(200, 3) * 3.0 + center
    sv = scipy_diagram(points, radius=3.0, center=center)
    assert verify(points, None, sv.vertices, sv.regions, radius=3.0, center=center).certified


def test_scipy_in_one_hemisphere_is_certified():
    points = sphere_sample(300, 4)
    points[:, 2] = np.abs(points[:, 2])
    sv = scipy_diagram(points)
    assert verify(points, None, sv.vertices, sv.regions).certified


def corrupt(kind, sv):
    vertices = sv.vertices.copy()
    regions = [list(r) for r in sv.regions]
    if kind == "moved vertex":
        vertices[5] = vertices[5] + 1e-3
        vertices[5] /= np.linalg.norm(vertices[5])
    elif kind == "dropped region":
        regions[7] = []
    elif kind == "missing vertex":
        regions[3] = regions[3][1:]
    elif kind == "swapped regions":
        regions[0], regions[1] = regions[1], regions[0]
    return vertices, regions


@pytest.mark.parametrize(
    "kind, words",
    [
        ("moved vertex", "coordinates"),
        ("dropped region", "cell"),
        ("missing vertex", "neighbour"),
        ("swapped regions", ""),
    ],
)
def test_corrupted_scipy_output_is_rejected_in_words(kind, words):
    points = sphere_sample(300, 5)
    sv = scipy_diagram(points)
    vertices, regions = corrupt(kind, sv)
    with pytest.raises(CertificateError) as raised:
        verify(points, None, vertices, regions)
    certificate = raised.value.certificate
    assert not certificate.certified and certificate.violation_count >= 1
    assert certificate.violations and words in " ".join(certificate.violations)
    assert "not the diagram" in str(raised.value)


def test_scipys_split_degree_four_vertices_are_rejected():
    # The cube's Voronoi vertices are the 6 face directions, each shared by 4 regions; scipy
    # gives one vertex per Delaunay triangle (12), two at the same place per face.
    points = polyhedron("cube")
    sv = scipy_diagram(points)
    assert len(sv.vertices) == 12
    with pytest.raises(CertificateError) as raised:
        verify(points, None, sv.vertices, sv.regions)
    assert "length zero" in " ".join(raised.value.certificate.violations)
    # This package's diagram of the same points has the 6 vertices and is certified.
    ours = SphericalLaguerreVoronoi(points)
    assert len(ours.vertices) == 6
    assert verify(points, None, ours.vertices, ours.regions).certified


@pytest.mark.parametrize("method", ["clip", "hull"])
def test_weighted_diagrams_certify_both_ways(method):
    points = sphere_sample(500, 6)
    radii = np.random.default_rng(6).uniform(0.0, 0.2, len(points))
    sl = SphericalLaguerreVoronoi(points, radii, method=method)
    assert sl.empty.any(), "the test needs hidden caps"
    own = sl.certify()
    assert own.certified and own.counts["hidden"] == int(sl.empty.sum())
    again = verify(points, radii, sl.vertices, sl.regions)
    assert again.certified and again.counts == own.counts
    # The same regions against other radii are wrong.
    with pytest.raises(CertificateError):
        verify(points, radii * 0.5, sl.vertices, sl.regions)


def test_duplicates_must_be_claimed():
    points = sphere_sample(50, 7)
    points = np.concatenate([points, points[:1]])
    sl = SphericalLaguerreVoronoi(points)
    assert verify(points, None, sl.vertices, sl.regions, duplicates=sl.duplicates).certified
    with pytest.raises(CertificateError) as raised:
        verify(points, None, sl.vertices, sl.regions)
    assert "repeats row 0" in " ".join(raised.value.certificate.violations)


def test_malformed_claims_raise_value_error():
    points = sphere_sample(20, 8)
    sv = scipy_diagram(points)
    regions = [list(r) for r in sv.regions]
    with pytest.raises(ValueError, match="one entry per point"):
        verify(points, None, sv.vertices, regions[:-1])
    bad = [r[:] for r in regions]
    bad[2][0] = len(sv.vertices)
    with pytest.raises(ValueError, match=r"regions\[2\] lists vertex"):
        verify(points, None, sv.vertices, bad)
    with pytest.raises(ValueError, match="shape"):
        verify(points, None, sv.vertices[:, :2], regions)
    nan = points.copy()
    nan[4, 1] = np.nan
    with pytest.raises(ValueError, match="row 4"):
        verify(nan, None, sv.vertices, regions)
    with pytest.raises(ValueError, match="tolerance"):
        verify(points, None, sv.vertices, regions, tolerance=-1.0)


@pytest.mark.parametrize("name", ["tetrahedron", "octahedron", "cube", "icosahedron"])
def test_centroids_of_platonic_solids_are_their_generators(name):
    points = polyhedron(name)
    sl = SphericalLaguerreVoronoi(points * 2.0 + 1.0, radius=2.0, center=[1.0, 1.0, 1.0])
    np.testing.assert_allclose(sl.centroids(), points * 2.0 + 1.0, atol=1e-12)


def test_centroids_of_empty_regions_are_nan():
    points = np.concatenate([polyhedron("octahedron"), polyhedron("octahedron")[:1]])
    c = SphericalLaguerreVoronoi(points).centroids()
    assert c.shape == (7, 3)
    assert np.isnan(c[6]).all() and np.isfinite(c[:6]).all()
