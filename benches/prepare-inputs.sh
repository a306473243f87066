#!/bin/sh
# Inputs for `cargo bench --bench construct`, and Qhull timings on the same caps.
#
#   benches/prepare-inputs.sh                 write target/bench-inputs/CASE-SIZE.csv for every
#                                             case and size (existing files are kept)
#   benches/prepare-inputs.sh qhull CASE N [--reps K]
#                                             time Qhull (scipy, benches/qhull.py) on the caps
#                                             of target/bench-inputs/CASE-N.csv (written first
#                                             when missing), with peak memory from
#                                             /usr/bin/time -v when available
#
# The inputs are written by `slvd gen CASE N` (the cases of the README, x,y,z,radius in
# radians). PEERS=/path/to/peers.py writes them with that generator instead (`peers.py gen
# CASE N FILE`, the same columns), for figures on its draws. Environment: SLVD_BENCH_MAX
# (default 1e6) limits the sizes, SLVD_BENCH_CASES (comma-separated) the cases; FORCE=1
# rewrites existing CSVs. Qhull and PEERS need numpy and scipy: they are installed into .venv
# on first use.
set -eu

if [ -n "${PEERS:-}" ]; then
    if [ ! -f "$PEERS" ]; then
        echo "PEERS=$PEERS: no such file" >&2
        exit 1
    fi
    PEERS=$(cd "$(dirname "$PEERS")" && pwd)/$(basename "$PEERS")
fi
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"

# python_with_scipy: make .venv hold numpy and scipy.
python_with_scipy() {
    if [ ! -x .venv/bin/python ]; then
        python3 -m venv .venv
    fi
    if ! .venv/bin/python -c 'import numpy, scipy' 2>/dev/null; then
        .venv/bin/pip install --quiet numpy scipy
    fi
}

# number SIZE: the integer a size such as 1e6 stands for.
number() {
    python3 -c 'import sys; print(int(float(sys.argv[1])))' "$1"
}

# write CASE SIZE: target/bench-inputs/CASE-SIZE.csv, unless it exists (or FORCE=1).
write() {
    out=target/bench-inputs/$1-$2.csv
    if [ -f "$out" ] && [ "${FORCE:-0}" != 1 ]; then
        return 0
    fi
    mkdir -p target/bench-inputs
    if [ -n "${PEERS:-}" ]; then
        python_with_scipy
        .venv/bin/python "$PEERS" gen "$1" "$(number "$2")" "$out.part.csv"
    else
        cargo run --quiet --release --bin slvd -- gen "$1" "$2" -o "$out.part.csv" --quiet
    fi
    mv "$out.part.csv" "$out"
    echo "wrote $out" >&2
}

if [ "${1:-}" = qhull ]; then
    [ $# -ge 3 ] || { echo "usage: $0 qhull CASE N [--reps K]" >&2; exit 2; }
    case_name=$2
    size=$3
    shift 3
    write "$case_name" "$size"
    python_with_scipy
    input=target/bench-inputs/$case_name-$size.csv
    if [ -x /usr/bin/time ]; then
        status=0
        /usr/bin/time -v -o target/qhull-time.log .venv/bin/python benches/qhull.py "$input" "$@" \
            || status=$?
        grep -E 'Maximum resident set size|Elapsed \(wall clock\)' target/qhull-time.log >&2
        exit "$status"
    fi
    exec .venv/bin/python benches/qhull.py "$input" "$@"
fi

max=$(number "${SLVD_BENCH_MAX:-1e6}")
cases=$(echo "${SLVD_BENCH_CASES:-equal,scaled,big,clustered}" | tr ',' ' ')
for case_name in $cases; do
    for size in 1e3 1e4 1e5 1e6; do
        [ "$(number "$size")" -le "$max" ] || continue
        write "$case_name" "$size"
    done
done
