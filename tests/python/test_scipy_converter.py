"""`scripts/scipy_to_slvd.py` round trip through `slvd verify`: scipy's correct diagrams are
certified (exit 0), corrupted ones rejected with the violations named (exit 1), and a
malformed diagram file is an input error (exit 2)."""
import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import SphericalVoronoi

ROOT = Path(__file__).resolve().parents[2]
SLVD = os.environ.get("SLVD", str(ROOT / "target" / "release" / "slvd"))
SCRIPT = ROOT / "scripts" / "scipy_to_slvd.py"

spec = importlib.util.spec_from_file_location("scipy_to_slvd", SCRIPT)
converter = importlib.util.module_from_spec(spec)
spec.loader.exec_module(converter)


def sphere_sample(n, seed):
    p = np.random.default_rng(seed).standard_normal((n, 3))
    return p / np.linalg.norm(p, axis=1, keepdims=True)


def scipy_output(points):
    sv = SphericalVoronoi(points)
    sv.sort_vertices_of_regions()
    return sv.vertices.copy(), [list(r) for r in sv.regions]


def verify(tmp_path, points, vertices, regions, *extra):
    caps, diagram = converter.to_slvd(points, vertices, regions)
    (tmp_path / "caps.csv").write_text(caps)
    (tmp_path / "diagram.json").write_text(json.dumps(diagram))
    return subprocess.run(
        [SLVD, "verify", str(tmp_path / "caps.csv"), str(tmp_path / "diagram.json"), *extra],
        capture_output=True,
        text=True,
    )


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_scipy_output_is_certified(tmp_path, seed):
    points = sphere_sample(300, seed)
    if seed == 2:
        points[:, 2] = np.abs(points[:, 2])  # one hemisphere
    result = verify(tmp_path, points, *scipy_output(points))
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.startswith("certified:")


def test_summary_counts(tmp_path):
    points = sphere_sample(200, 3)
    vertices, regions = scipy_output(points)
    result = verify(tmp_path, points, vertices, regions, "--format", "summary")
    assert result.returncode == 0, result.stdout + result.stderr
    summary = json.loads(result.stdout)
    assert summary["certified"] is True and summary["violations"] == 0
    counts = summary["counts"]
    assert counts["caps"] == counts["cells"] == 200
    assert counts["vertices"] == counts["coordinates"] == len(vertices) == 396


def test_the_script_as_a_program(tmp_path):
    points = sphere_sample(150, 4)
    with open(tmp_path / "points.csv", "w") as f:
        f.write("x,y,z\n")
        f.writelines("%r,%r,%r\n" % tuple(map(float, p)) for p in points)
    subprocess.run(
        [sys.executable, str(SCRIPT), str(tmp_path / "points.csv"), str(tmp_path / "caps.csv"),
         str(tmp_path / "d.json")],
        check=True,
    )
    result = subprocess.run(
        [SLVD, "verify", str(tmp_path / "caps.csv"), str(tmp_path / "d.json")],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stdout + result.stderr


def moved_vertex(vertices, regions):
    vertices[5] += 1e-3
    vertices[5] /= np.linalg.norm(vertices[5])


def dropped_region(vertices, regions):
    regions[7] = []


def missing_vertex(vertices, regions):
    regions[3] = regions[3][1:]


def swapped_regions(vertices, regions):
    regions[0], regions[1] = regions[1], regions[0]


def swapped_vertices(vertices, regions):
    vertices[[2, 9]] = vertices[[9, 2]]


@pytest.mark.parametrize(
    "corruption, words",
    [
        (moved_vertex, "coordinates: vertex"),
        (dropped_region, "cell"),
        (missing_vertex, "neighbour"),
        (swapped_regions, ""),
        (swapped_vertices, "cell"),
    ],
)
def test_corrupted_output_is_rejected(tmp_path, corruption, words):
    points = sphere_sample(300, 5)
    vertices, regions = scipy_output(points)
    corruption(vertices, regions)
    result = verify(tmp_path, points, vertices, regions)
    assert result.returncode == 1, result.stdout + result.stderr
    assert result.stdout.startswith("NOT certified:")
    assert words in result.stdout
    assert result.stdout.count("\n  - ") >= 1


def test_split_degree_four_vertices_are_rejected(tmp_path):
    # The cube's 8 directions: 6 Voronoi vertices of degree 4; scipy gives one per Delaunay
    # triangle, 12, joined in pairs by edges of length zero.
    cube = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    cube /= np.linalg.norm(cube, axis=1, keepdims=True)
    vertices, regions = scipy_output(cube)
    assert len(vertices) == 12
    result = verify(tmp_path, cube, vertices, regions)
    assert result.returncode == 1, result.stdout + result.stderr
    assert "length zero" in result.stdout


def test_malformed_diagram_file_is_an_input_error(tmp_path):
    points = sphere_sample(20, 6)
    (tmp_path / "caps.csv").write_text(converter.to_slvd(points, *scipy_output(points))[0])
    (tmp_path / "diagram.json").write_text('{"vertices": [[0, 0, 1]], "cells": [}')
    result = subprocess.run(
        [SLVD, "verify", str(tmp_path / "caps.csv"), str(tmp_path / "diagram.json")],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 2
    assert "diagram" in result.stderr
