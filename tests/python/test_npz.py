"""`slvd diagram --format npz` read by numpy: every array named in the README, with the
documented dtypes and shapes, and consistent with the JSON output of the same diagram."""
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
SLVD = os.environ.get("SLVD", str(ROOT / "target" / "release" / "slvd"))
# Four caps around a tetrahedron, a cap hidden inside cap 0, a duplicate of cap 1.
CAPS = "lon,lat,radius\n0,90,30\n0,-30,30\n120,-30,30\n240,-30,30\n0,89,1\n0,-30,30\n"


def run(*args, stdin=None):
    return subprocess.run([SLVD, *args], input=stdin, capture_output=True, check=True)


@pytest.fixture(params=["clip", "hull"])
def outputs(request, tmp_path):
    caps = tmp_path / "caps.csv"
    caps.write_text(CAPS)
    archive = tmp_path / "d.npz"
    run("diagram", str(caps), "--method", request.param, "--format", "npz", "-o", str(archive))
    text = run("diagram", str(caps), "--method", request.param).stdout
    with np.load(archive) as npz:
        arrays = {name: npz[name] for name in npz.files}
    return arrays, json.loads(text)


def test_names_dtypes_and_shapes(outputs):
    a, _ = outputs
    expected = {
        "vertices": (np.float64, (4, 3)),
        "nonempty": (np.bool_, (6,)),
        "cell_offsets": (np.int64, (7,)),
        "cell_vertices": (np.uint32, (12,)),
        "neighbor_offsets": (np.int64, (7,)),
        "cell_neighbors": (np.uint32, (12,)),
        "areas": (np.float64, (6,)),
        "edge_cells": (np.uint32, (6, 2)),
        "edge_vertices": (np.uint32, (6, 2)),
        "edge_normals": (np.float64, (6, 3)),
        "delaunay": (np.uint32, (6, 2)),
        "duplicates": (np.uint32, (1, 2)),
    }
    assert sorted(a) == sorted(expected)
    for name, (dtype, shape) in expected.items():
        assert a[name].dtype == dtype, name
        assert a[name].shape == shape, name


def test_arrays_match_the_json(outputs):
    a, d = outputs
    assert np.array_equal(a["vertices"], np.array(d["vertices"]))
    for i, cell in enumerate(d["cells"]):
        assert a["nonempty"][i] == (cell is not None)
        lo, hi = a["cell_offsets"][i], a["cell_offsets"][i + 1]
        nlo, nhi = a["neighbor_offsets"][i], a["neighbor_offsets"][i + 1]
        if cell is None:
            assert lo == hi and nlo == nhi and a["areas"][i] == 0.0
        else:
            assert a["cell_vertices"][lo:hi].tolist() == cell["vertices"]
            assert a["cell_neighbors"][nlo:nhi].tolist() == cell["neighbors"]
            assert a["areas"][i] == cell["area"]
    assert a["areas"].sum() == pytest.approx(4 * np.pi)
    assert a["edge_cells"].tolist() == [e["cells"] for e in d["edges"]]
    assert a["edge_vertices"].tolist() == [e["vertices"] for e in d["edges"]]
    assert np.array_equal(a["edge_normals"], np.array([e["normal"] for e in d["edges"]]))
    assert a["delaunay"].tolist() == d["delaunay"]
    assert a["duplicates"].tolist() == d["duplicates"] == [[5, 1]]


def test_two_hemispheres_mark_edges_without_vertices(tmp_path):
    archive = tmp_path / "h.npz"
    caps = "lon,lat,radius\n0,90,10\n0,-90,10\n"
    run("diagram", "-", "--format", "npz", "-o", str(archive), stdin=caps.encode())
    with np.load(archive) as a:
        assert a["vertices"].shape == (0, 3)
        assert a["edge_vertices"].tolist() == [[4294967295, 4294967295]]
        assert a["cell_offsets"].tolist() == [0, 0, 0]
        assert a["neighbor_offsets"].tolist() == [0, 1, 2]
        assert a["cell_neighbors"].tolist() == [1, 0]


def test_gen_npy_is_read_by_numpy(tmp_path):
    out = tmp_path / "caps.npy"
    run("gen", "clustered", "1000", "-o", str(out))
    caps = np.load(out)
    assert caps.shape == (1000, 4) and caps.dtype == np.float64
    assert np.allclose(np.linalg.norm(caps[:, :3], axis=1), 1.0)
    assert caps[:, 2].min() >= np.cos(np.radians(30.0))
    assert 0.0 <= caps[:, 3].min() and caps[:, 3].max() < 0.1
    # numpy's own file of the same values reads into the same diagram.
    again = tmp_path / "numpy.npy"
    np.save(again, np.asfortranarray(caps))
    first = run("diagram", str(out), "--radius-unit", "rad").stdout
    assert first == run("diagram", str(again), "--radius-unit", "rad").stdout
