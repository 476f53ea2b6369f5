#!/usr/bin/env bash
# The belief's threshold chosen for the pose (issue 19, items 1 and 2), on the training streets
# only, as scripts/choose_threshold.sh chose the model's: the suite's scenarios at seeds 6-8
# (data/suites/threshold_training.txt), never its test seeds 1-5, never depot, never the drive.
#
#   1. the training streets simulated and run with `none` (scripts/bench_suite.sh --suite, into
#      build/suite/threshold_training/; kept when done);
#   2. `full` with the shipped model, the belief off (`off`) and on at each threshold T of
#      THRESHOLDS (`bT`: `run --belief --belief-threshold T`, the other belief settings at their
#      defaults), on every training street (scripts/measure_variants.sh --suite, into
#      build/belief_choice/runs/);
#   3. scripts/threshold_table.py --prefix b --pair-with off: per variant the median over the
#      streets of the paired ratio ATE / ATE(none), the runs lower than `off`, the live F1 and the
#      static-point loss; the lowest median ratio is the choice, `off` included
#      (docs/data/belief_choice/choice.json).
#
#   bash scripts/choose_belief.sh [--jobs N] [THRESHOLD ...]     about 10 min on 2 cores
#
# The choice goes into DynamicBeliefConfig's defaults by hand, with the table (docs/belief.md).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=2
thresholds=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --jobs) jobs="$2"; shift 2 ;;
    *) thresholds+=("$1"); shift ;;
  esac
done
[[ ${#thresholds[@]} -gt 0 ]] || thresholds=(-2 -1 0 1 2)
suite=data/suites/threshold_training.txt
bash scripts/bench_suite.sh --suite "$suite" --jobs "$jobs"
variants=("off=--mode full")
for t in "${thresholds[@]}"; do variants+=("b$t=--mode full --belief --belief-threshold $t"); done
bash scripts/measure_variants.sh --suite "$suite" --out build/belief_choice/runs --jobs "$jobs" "${variants[@]}"
mkdir -p docs/data/belief_choice
python3 scripts/threshold_table.py --runs build/belief_choice/runs --suite build/suite/threshold_training \
  --prefix b --pair-with off --json docs/data/belief_choice/choice.json
