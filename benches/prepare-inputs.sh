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
# rewrites existing CSVs. Creates .venv with numpy and scipy on first use.
set -eu

root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"

if [ -n "${PEERS:-}" ] && [ ! -f "$PEERS" ]; then
    echo "PEERS=$PEERS: no such file" >&2
    exit 1
fi

if [ ! -x .venv/bin/python ]; then
    python3 -m venv .venv
fi
if ! .venv/bin/python -c 'import numpy, scipy' 2>/dev/null; then
    .venv/bin/pip install --quiet numpy scipy
fi

# number SIZE: the integer a size such as 1e6 stands for.
number() {
    .venv/bin/python -c "print(int(float('$1')))"
}

# write CASE SIZE: target/bench-inputs/CASE-SIZE.csv, unless it exists (or FORCE=1).
write() {
    out=target/bench-inputs/$1-$2.csv
    if [ -f "$out" ] && [ "${FORCE:-0}" != 1 ]; then
        return 0
    fi
    mkdir -p target/bench-inputs
    if [ -n "${PEERS:-}" ]; then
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
    input=target/bench-inputs/$case_name-$size.csv
    if [ -x /usr/bin/time ]; then
        /usr/bin/time -v .venv/bin/python benches/qhull.py "$input" "$@" 2>target/qhull-time.log
        grep -E 'Maximum resident set size|Elapsed \(wall clock\)' target/qhull-time.log >&2
    else
        .venv/bin/python benches/qhull.py "$input" "$@"
    fi
    exit 0
fi

max=$(number "${SLVD_BENCH_MAX:-1e6}")
cases=$(echo "${SLVD_BENCH_CASES:-equal,scaled,big,clustered}" | tr ',' ' ')
for case_name in $cases; do
    for size in 1e3 1e4 1e5 1e6; do
        [ "$(number "$size")" -le "$max" ] || continue
        write "$case_name" "$size"
    done
done
