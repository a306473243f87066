"""Time SphericalLaguerreVoronoi against scipy's SphericalVoronoi, and against the Rust CLI.

On the same random points (uniform on the sphere, equal radii: the ordinary diagram), in one
run, for each size: ``SphericalLaguerreVoronoi(points)`` plus ``calculate_areas()`` against
``scipy.spatial.SphericalVoronoi(points)`` plus ``calculate_areas()``, and their ratio. Then,
at the largest size, the overhead of the Python construction over the same construction from
Rust: the example ``construct_points`` (caps of radius 0, then the diagram with its areas, as
a library user calls them) on the same points, and for reference ``slvd diagram --format
summary``, whose ``construction_seconds`` leave out the caps (they are built while reading).

    cargo build --release --bin slvd --example construct_points    # the Rust baselines
    python python/bench/bench_scipy.py [--sizes 1e5,1e6] [--reps 3]

Each figure is the best of ``--reps`` runs (scipy: one run at sizes of 1e6 and more, it takes
tens of seconds). Timings on a shared machine are noisy; compare the figures of one run.
"""

import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.spatial import SphericalVoronoi

from spherical_laguerre import SphericalLaguerreVoronoi


def sphere_points(n, seed):
    rng = np.random.default_rng(seed)
    p = rng.standard_normal((n, 3))
    return p / np.linalg.norm(p, axis=1, keepdims=True)


def best_of(reps, run, *args):
    """The smallest wall-clock time of ``reps`` calls of ``run(*args)``."""
    best = float("inf")
    for _ in range(reps):
        start = time.perf_counter()
        run(*args)
        best = min(best, time.perf_counter() - start)
    return best


def ours(points, method):
    return SphericalLaguerreVoronoi(points, method=method).calculate_areas()


def scipys(points):
    return SphericalVoronoi(points).calculate_areas()


def example_seconds(example, points, method, reps):
    """The best time of the Rust example ``construct_points`` on the points (radius 0)."""
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "points.f64")
        points.astype("<f8").tofile(path)
        runs = []
        for _ in range(reps):
            result = subprocess.run([example, path, method], check=True, capture_output=True)
            runs.append(float(result.stdout.split()[0]))
        return min(runs)


def slvd_seconds(slvd, points, method, reps):
    """The best ``construction_seconds`` of ``slvd diagram`` on the points (radius 0)."""
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "points.csv")
        with open(path, "w", newline="") as f:
            out = csv.writer(f)
            out.writerow(["x", "y", "z", "radius"])
            out.writerows([repr(x), repr(y), repr(z), "0"] for x, y, z in points.tolist())
        command = [slvd, "diagram", path, "--radius-unit", "rad", "--format", "summary"]
        command += ["--method", method]
        runs = []
        for _ in range(reps):
            result = subprocess.run(command, check=True, capture_output=True, text=True)
            runs.append(json.loads(result.stdout)["construction_seconds"])
        return min(runs)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="1e5,1e6", help="comma-separated point counts")
    parser.add_argument("--reps", type=int, default=3, help="runs per figure (best is kept)")
    parser.add_argument("--method", default="clip", choices=["clip", "hull"])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--slvd", default="target/release/slvd", help="the Rust CLI binary")
    parser.add_argument(
        "--example",
        default="target/release/examples/construct_points",
        help="the Rust example timing caps and diagram",
    )
    args = parser.parse_args()
    sizes = [int(float(s)) for s in args.sizes.split(",")]

    print(f"method={args.method}, best of {args.reps} (scipy: 1 run from 1e6 points)")
    print(f"{'points':>9} {'this package':>13} {'scipy':>9} {'ratio':>7}")
    for n in sizes:
        points = sphere_points(n, args.seed)
        # Same answer first (areas of the ordinary diagram), outside the timings.
        if n <= 100_000:
            np.testing.assert_allclose(ours(points, args.method), scipys(points), atol=1e-10)
        t_ours = best_of(args.reps, ours, points, args.method)
        t_scipy = best_of(1 if n >= 1_000_000 else args.reps, scipys, points)
        print(f"{n:>9} {t_ours:>12.3f}s {t_scipy:>8.3f}s {t_scipy / t_ours:>6.1f}x", flush=True)

    n = max(sizes)
    points = sphere_points(n, args.seed)
    missing = [p for p in (args.example, args.slvd) if not os.path.exists(p)]
    if missing:
        print(f"(no {', '.join(missing)}: build the Rust baselines, see the script's doc)")
        return 0
    t_python = best_of(args.reps, ours, points, args.method)
    t_rust = example_seconds(args.example, points, args.method, args.reps)
    t_slvd = slvd_seconds(args.slvd, points, args.method, args.reps)
    sv = SphericalLaguerreVoronoi(points, method=args.method)
    t_regions = best_of(1, getattr, sv, "regions")
    print(f"at {n} points, caps to diagram with areas:")
    print(f"  Python, SphericalLaguerreVoronoi + calculate_areas  {t_python:.3f}s")
    print(f"  Rust, Cap::from_vector + diagram (construct_points) {t_rust:.3f}s")
    print(f"  overhead of Python over Rust {100 * (t_python / t_rust - 1):+.1f}%")
    print(f"  (slvd construction_seconds, without the caps: {t_slvd:.3f}s;")
    print(f"   the regions as lists of lists, built on first access: {t_regions:.3f}s more)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
