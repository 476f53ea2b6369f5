#!/usr/bin/env bash
# MLP inference side by side in one run: mlpslam's kernels, Eigen (portable, AVX2, -march=native)
# and, where PyTorch is installed and MLPSLAM_WITH_PYTHON_REFERENCES=1, PyTorch on one thread
# (eager, TorchScript frozen, optimize_for_inference, oneDNN), interleaved round by round, then one
# table (scripts/bench_compare_table.py): µs per batch, GFLOP/s, fraction of the FMA peak measured
# in the same run (best-of-N against best-of-N), time relative to mlpslam's AVX-512 kernel and to
# the paper's 0.18 ms.
#
#   scripts/bench_compare.sh [--build-dir build/release] [--rounds 5] [--repetitions 3]
#                            [--min-time 0.05] [--batches 1,8,200,2000] [--keep DIR] [--no-build]
#   MLPSLAM_WITH_PYTHON_REFERENCES=1 scripts/bench_compare.sh ...
#
# Builds bench_mlp (niced, one job) unless --no-build. Run it on a quiet machine and do not build
# anything else meanwhile; each round runs every C++ row --repetitions times and then every
# PyTorch row as often, so slow drifts of the machine hit both sides alike.
set -euo pipefail

invocation="scripts/bench_compare.sh $*"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="$root/build/release"
rounds=5
reps=3
min_time=0.05
batches="1,8,200,2000"
keep=""
do_build=1
while [[ $# -gt 0 ]]; do
    case "$1" in
        --build-dir) build_dir="$2"; shift 2 ;;
        --rounds) rounds="$2"; shift 2 ;;
        --repetitions) reps="$2"; shift 2 ;;
        --min-time) min_time="$2"; shift 2 ;;
        --batches) batches="$2"; shift 2 ;;
        --keep) keep="$2"; shift 2 ;;
        --no-build) do_build=0; shift ;;
        -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
        *) echo "bench_compare.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
    esac
done

if [[ $do_build == 1 ]]; then
    if [[ ! -f "$build_dir/CMakeCache.txt" ]]; then
        echo "bench_compare.sh: no CMake build in $build_dir (run cmake --preset release first)" >&2
        exit 2
    fi
    nice -n 10 cmake --build "$build_dir" -j1 --target bench_mlp >&2
fi
bench="$build_dir/bin/bench_mlp"
[[ -x "$bench" ]] || { echo "bench_compare.sh: $bench not found (build the bench_mlp target)" >&2; exit 2; }

# Debian's python3-torch lives in /usr/bin/python3, not in a pyenv python3 earlier on PATH.
torch_py=""
if [[ "${MLPSLAM_WITH_PYTHON_REFERENCES:-0}" == 1 ]]; then
    for py in /usr/bin/python3 "$(command -v python3 || true)"; do
        if [[ -n "$py" && -x "$py" ]] && "$py" -c 'import torch' 2>/dev/null; then torch_py="$py"; break; fi
    done
    [[ -n "$torch_py" ]] || echo "bench_compare.sh: MLPSLAM_WITH_PYTHON_REFERENCES=1 but no python3 can import torch: C++ rows only" >&2
fi
table_py="$(command -v python3 || echo /usr/bin/python3)"

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
batch_re="${batches//,/|}"
filter="^BM_FmaPeak/|^BM_Mlp/[^/]+/(avx512|avx2|eigen|eigen-avx2|eigen-native)/($batch_re)\$"

echo "bench_compare.sh: $(date -u '+%Y-%m-%d %H:%M UTC'), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), load average $(cut -d' ' -f1-3 /proc/loadavg)" >&2
cpp_files=()
torch_files=()
for ((r = 1; r <= rounds; ++r)); do
    echo "bench_compare.sh: round $r/$rounds: bench_mlp" >&2
    "$bench" --benchmark_filter="$filter" --benchmark_repetitions="$reps" --benchmark_min_time="$min_time" \
        --benchmark_format=json > "$work/cpp_$r.json" 2> "$work/cpp_$r.err"
    cpp_files+=("$work/cpp_$r.json")
    if [[ -n "$torch_py" ]]; then
        echo "bench_compare.sh: round $r/$rounds: PyTorch" >&2
        "$torch_py" "$root/scripts/bench_torch.py" --batches "$batches" --repetitions "$reps" --min-time "$min_time" \
            --out "$work/torch_$r.json"
        torch_files+=("$work/torch_$r.json")
    fi
done
if [[ -n "$keep" ]]; then
    mkdir -p "$keep"
    cp "${cpp_files[@]}" ${torch_files[@]+"${torch_files[@]}"} "$keep"/
fi

echo "Measured $(date -u '+%Y-%m-%d %H:%M UTC') on $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), load average at the end $(cut -d' ' -f1-3 /proc/loadavg)"
echo "Command: ${MLPSLAM_WITH_PYTHON_REFERENCES:+MLPSLAM_WITH_PYTHON_REFERENCES=$MLPSLAM_WITH_PYTHON_REFERENCES }$invocation"
echo
if [[ -n "$torch_py" ]]; then
    "$table_py" "$root/scripts/bench_compare_table.py" "${cpp_files[@]}" --torch "${torch_files[@]}"
else
    [[ "${MLPSLAM_WITH_PYTHON_REFERENCES:-0}" == 1 ]] || echo "(PyTorch rows need MLPSLAM_WITH_PYTHON_REFERENCES=1 and python3-torch.)"
    echo "PyTorch not found or not requested: C++ rows only."
    "$table_py" "$root/scripts/bench_compare_table.py" "${cpp_files[@]}"
fi
