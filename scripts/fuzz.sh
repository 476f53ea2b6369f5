#!/usr/bin/env bash
# Builds the libFuzzer harnesses of fuzz/ with clang-16 (-fsanitize=fuzzer,address,undefined) in
# build/fuzz and runs each for SECONDS seconds (default 20) on the committed seed corpus
# fuzz/corpus/<harness>/ (new inputs go to build/fuzz/corpus/<harness>/). An input that crashes
# a harness is saved in fuzz/crashes/ and the script exits 1 after running the others.
# Usage: scripts/fuzz.sh [SECONDS] [HARNESS...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-20}"
shift || true
MLPSLAM_WITH_FUZZ=1 bash scripts/install_deps.sh
build=build/fuzz
cmake -S fuzz -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++-16 >/dev/null
cmake --build "$build" -j "${MLPSLAM_FUZZ_JOBS:-2}"
harnesses=("$@")
if ((${#harnesses[@]} == 0)); then
  for src in fuzz/fuzz_*.cpp; do h=$(basename "$src" .cpp); harnesses+=("${h#fuzz_}"); done
fi
mkdir -p fuzz/crashes "$build/logs"
failed=()
for h in "${harnesses[@]}"; do
  mkdir -p "$build/corpus/$h"
  log="$build/logs/$h.log"
  # -max_len: the readers' line cap is 1 MiB, but short inputs find more per second.
  if "$build/fuzz_$h" -max_total_time="$seconds" -max_len=8192 -timeout=10 -rss_limit_mb=2048 \
       -artifact_prefix="fuzz/crashes/$h-" -print_final_stats=1 \
       "$build/corpus/$h" "fuzz/corpus/$h" >"$log" 2>&1; then
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')
    echo "fuzz_$h: clean, $runs runs in ${seconds} s"
  else
    echo "fuzz_$h: FAILED (log $log; input saved in fuzz/crashes/)" >&2
    grep -E 'ERROR|invariant failed|runtime error|Test unit written' "$log" | head -5 >&2 || true
    failed+=("$h")
  fi
done
if ((${#failed[@]})); then
  echo "fuzzing found problems in: ${failed[*]}" >&2
  exit 1
fi
