#!/bin/sh
# Inputs for `cargo bench --bench construct`, and Qhull timings on the same caps.
#
#   benches/prepare-inputs.sh                 write target/bench-inputs/CASE-SIZE.csv for every
#                                             case and size (existing files are kept)
#   benches/prepare-inputs.sh qhull CASE N [--reps K]
#                                             time Qhull (scipy) on the same caps, with peak
#                                             memory from /usr/bin/time -v when available
#
# Environment: SLVD_BENCH_MAX (default 1e6) limits the sizes, SLVD_BENCH_CASES (comma-separated)
# the cases; PEERS is the path of peers.py (default: shared/bench/peers.py beside or above the
# repository); FORCE=1 rewrites existing CSVs. Creates .venv with numpy and scipy on first use.
set -eu

root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"

if [ -z "${PEERS:-}" ]; then
    for candidate in ../shared/bench/peers.py ../../shared/bench/peers.py ../../../shared/bench/peers.py; do
        if [ -f "$candidate" ]; then
            PEERS=$candidate
            break
        fi
    done
fi
if [ -z "${PEERS:-}" ] || [ ! -f "$PEERS" ]; then
    echo "peers.py not found: set PEERS=/path/to/shared/bench/peers.py" >&2
    exit 1
fi

if [ ! -x .venv/bin/python ]; then
    python3 -m venv .venv
fi
if ! .venv/bin/python -c 'import numpy, scipy' 2>/dev/null; then
    .venv/bin/pip install --quiet numpy scipy
fi

if [ "${1:-}" = qhull ]; then
    shift
    if [ -x /usr/bin/time ]; then
        /usr/bin/time -v .venv/bin/python "$PEERS" qhull "$@" 2>target/qhull-time.log
        grep -E 'Maximum resident set size|Elapsed \(wall clock\)' target/qhull-time.log >&2
    else
        .venv/bin/python "$PEERS" qhull "$@"
    fi
    exit 0
fi

max=$(.venv/bin/python -c "print(int(float('${SLVD_BENCH_MAX:-1e6}')))")
cases=$(echo "${SLVD_BENCH_CASES:-equal,scaled,big,clustered}" | tr ',' ' ')
mkdir -p target/bench-inputs
for case in $cases; do
    for size in 1e3 1e4 1e5 1e6; do
        n=$(.venv/bin/python -c "print(int(float('$size')))")
        [ "$n" -le "$max" ] || continue
        out=target/bench-inputs/$case-$size.csv
        if [ -f "$out" ] && [ "${FORCE:-0}" != 1 ]; then
            continue
        fi
        .venv/bin/python "$PEERS" gen "$case" "$n" "$out.part"
        mv "$out.part" "$out"
        echo "wrote $out" >&2
    done
done
