"""Shared helpers of the Python tests: inputs of the kinds scipy's own tests use, and
independent oracles (brute-force Laguerre proximity, region comparison by coordinates)."""

import itertools
import os

import numpy as np
from hypothesis import settings

# Reproducible runs by default: the same examples every time, no example database.
# HYPOTHESIS_PROFILE=random explores new examples on each run.
settings.register_profile("fixed", derandomize=True, database=None, deadline=None)
settings.register_profile("random", deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "fixed"))

GOLDEN = (1.0 + 5.0**0.5) / 2.0


def sphere_sample(n, seed, dim=3):
    """``n`` directions uniform on the unit sphere (normal samples, normalised)."""
    rng = np.random.default_rng(seed)
    p = rng.standard_normal((n, dim))
    return p / np.linalg.norm(p, axis=1, keepdims=True)


def polyhedron(name):
    """Vertices of a Platonic solid, normalised."""
    cube = np.array(list(itertools.product([-1.0, 1.0], repeat=3)))
    even = lambda rows: np.concatenate([np.roll(rows, k, axis=1) for k in range(3)])
    if name == "tetrahedron":
        p = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], dtype=float)
    elif name == "octahedron":
        p = np.concatenate([np.eye(3), -np.eye(3)])
    elif name == "cube":
        p = cube
    elif name == "icosahedron":
        p = even(np.array([[0, s, t * GOLDEN] for s in (-1, 1) for t in (-1, 1)], dtype=float))
    elif name == "dodecahedron":
        ring = np.array([[0, s / GOLDEN, t * GOLDEN] for s in (-1, 1) for t in (-1, 1)])
        p = np.concatenate([cube, even(ring)])
    else:
        raise ValueError(name)
    return p / np.linalg.norm(p, axis=1, keepdims=True)


def proximities(directions, centres, radii):
    """The Laguerre proximities ``L_i(u) = (u . c_i) / cos r_i``, (M, N), in float64."""
    u = directions / np.linalg.norm(directions, axis=1, keepdims=True)
    c = centres / np.linalg.norm(centres, axis=1, keepdims=True)
    return (u @ c.T) / np.cos(radii)[None, :]


def distinct_rows(points, tol):
    """Indices of a representative of every cluster of rows closer than ``tol``."""
    keep = []
    for i, p in enumerate(points):
        if all(np.linalg.norm(p - points[k]) > tol for k in keep):
            keep.append(i)
    return keep


def same_vertex_set(a, b, tol):
    """Whether two small (k, 3) coordinate sets are equal up to ``tol`` (a bijection)."""
    if len(a) != len(b):
        return False
    d = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)
    return bool(np.all(d.min(axis=1) <= tol) and np.all(d.min(axis=0) <= tol))


def turns_counter_clockwise(vertices, region):
    """Whether every corner of a region turns left seen from outside the sphere: each vertex
    lies left of the great circle through the two before it, ``det(v_k, v_k+1, v_k+2) > 0``."""
    v = vertices[region]
    v = v / np.linalg.norm(v, axis=1, keepdims=True)
    # Vertices split by rounding of degenerate input (a few ulps apart) count once.
    v = v[[k for k in range(len(v)) if np.linalg.norm(v[k] - v[k - 1]) > 1e-9 or k == 0]]
    turns = np.einsum("ij,ij->i", np.cross(v, np.roll(v, -1, axis=0)), np.roll(v, -2, axis=0))
    return bool(np.all(turns > 0))
